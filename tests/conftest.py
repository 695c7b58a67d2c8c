"""Shared helpers: grids, grid files written with netCDF4 directly, and the real CLI."""

from __future__ import annotations

import atexit
import contextlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
if "GLIDERMISSION_CACHE" not in os.environ:  # the suite's grid cache is its own, and goes with it
    os.environ["GLIDERMISSION_CACHE"] = tempfile.mkdtemp(prefix="glidermission-cache-")
    atexit.register(shutil.rmtree, os.environ["GLIDERMISSION_CACHE"], True)

from glidermission.ocean import GridMap


def kept(values) -> np.ndarray:
    """Currents as a map keeps them (ocean/gridmap.py): the nearest float32 of each value, in a float64 array for the
    oracles' arithmetic."""
    return np.asarray(values, dtype=np.float64).astype(np.float32).astype(np.float64)


def make_grid(u, v, depth, cell=1000.0) -> GridMap:
    u = np.asarray(u, dtype=float)
    ny, nx = u.shape
    return GridMap(x=np.arange(nx) * cell, y=np.arange(ny) * cell, u=u, v=np.asarray(v, dtype=float),
                   depth=np.asarray(depth, dtype=float), cell_size_m=cell)


def write_grid_nc(path: Path, u, v, depth, cell=1000.0, drop=(), attrs=None) -> Path:
    """Write a grid-map file with netCDF4 itself, independently of the package's writer."""
    import netCDF4

    u = np.asarray(u, dtype=float)
    ny, nx = u.shape
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("y", ny)
        ds.createDimension("x", nx)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(nx) * cell
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(ny) * cell
        for name, data in (("u", u), ("v", v), ("depth", depth)):
            if name not in drop:
                ds.createVariable(name, "f8", ("y", "x"))[:] = np.asarray(data, dtype=float)
        ds.cell_size_m = cell
        for key, value in (attrs or {}).items():
            setattr(ds, key, value)
    return path


def random_field(rng, ny, nx, ratio, speed, islands=0.0, smooth=True):
    """A current field with max|Vc| = ratio·speed, optional random islands. Its values are float32's, as products
    ship currents and a map keeps them (in float64 arrays, for the oracles' arithmetic)."""
    if smooth:
        yy, xx = np.mgrid[0:ny, 0:nx]
        u = np.zeros((ny, nx))
        v = np.zeros((ny, nx))
        for _ in range(4):
            kx, ky = rng.uniform(0.05, 0.5, 2)
            px, py = rng.uniform(0, 2 * np.pi, 2)
            a = rng.normal(size=2)
            u += a[0] * np.sin(kx * xx + px) * np.cos(ky * yy + py)
            v += a[1] * np.cos(kx * xx + py) * np.sin(ky * yy + px)
    else:
        u = rng.normal(size=(ny, nx))
        v = rng.normal(size=(ny, nx))
    peak = np.hypot(u, v).max()
    u, v = kept(u * (ratio * speed / peak)), kept(v * (ratio * speed / peak))
    depth = rng.uniform(50, 3000, (ny, nx))
    depth[rng.random((ny, nx)) < islands] = -10.0
    return u, v, depth


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run([sys.executable, "-m", "glidermission", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout, env=env)


def reported(stderr: str) -> list[str]:
    """The lines a command said on stderr beyond its progress lines (a long stage's "… " lines)."""
    return [line for line in stderr.strip().splitlines() if not line.startswith("… ")]


def one_line(ran, status: int = 2) -> str:
    assert ran.escaped is None, ran.escaped
    assert ran.returncode == status, (ran.stdout, ran.stderr)
    lines = reported(ran.stderr)
    assert len(lines) == 1 and lines[0].startswith("error: "), ran.stderr
    return lines[0]


@dataclass(frozen=True)
class Ran:
    """A command run in this process: exit status, its two streams, and an exception that escaped the CLI."""

    returncode: int
    stdout: str
    stderr: str
    escaped: BaseException | None


def invoke(*args: str, cwd: Path | None = None) -> Ran:
    """The real CLI in-process (typer's CliRunner), for tables of cases that need no process of their own."""
    from typer.testing import CliRunner

    from glidermission.cli import app

    previous = signal.getsignal(signal.SIGINT), sys.unraisablehook  # a command takes Ctrl-C over while it runs
    try:
        with contextlib.chdir(cwd or Path.cwd()):
            result = CliRunner().invoke(app, [str(a) for a in args], prog_name="glidermission")
    finally:
        signal.signal(signal.SIGINT, previous[0])
        sys.unraisablehook = previous[1]
    escaped = None if result.exception is None or isinstance(result.exception, SystemExit) else result.exception
    return Ran(result.exit_code, result.stdout, result.stderr, escaped)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@dataclass(frozen=True)
class Program:
    """A third-party program to run: its command line and environment."""

    argv: list[str]
    env: dict[str, str]


@pytest.fixture(scope="session")
def mavproxy(tmp_path_factory) -> Program:
    """MAVProxy, installed for the tests without its map and video dependencies (opencv, vtk, wx): the wp and
    signing modules the tests drive need none of them, and they would double the test install."""
    import importlib.util

    env = dict(os.environ)
    if importlib.util.find_spec("MAVProxy") is None:
        target = tmp_path_factory.mktemp("mavproxy")
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target),
                        "mavproxy>=1.8"], check=True, timeout=600, capture_output=True)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(target), env.get("PYTHONPATH")]))
    return Program([sys.executable, "-m", "MAVProxy.mavproxy"], env)
