"""Our own files as a hostile or broken copy of them comes: a link to a device, a pipe, a sparse giant, a file
declaring absurd sizes. Each reader refuses it in one line (exit 2) from the file's type, size or header, before
reading it into memory, and says what it is."""

from __future__ import annotations

import os
import shutil
import time

import netCDF4
import numpy as np
import pytest
from conftest import invoke, reported

from glidermission.resources import bundled

DATA = bundled("data")


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("own") / "plan"
    ran = invoke("plan", "--out", out, "--formats", "json,waypoints,plan")
    assert ran.returncode == 0, ran.stderr
    return out


def _broken(path, kind: str) -> None:
    path.unlink(missing_ok=True)
    if kind == "a link to /dev/zero":
        os.symlink("/dev/zero", path)
    elif kind == "a pipe":
        os.mkfifo(path)
    else:  # a sparse file of 4 GiB: no disk, but reading it would fill the memory
        with open(path, "wb") as f:
            f.truncate(4 * 2**30)


KINDS = ["a link to /dev/zero", "a pipe", "a sparse giant"]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name, command", [
    ("plan.json", ("simulate", "{dir}", "--out", "{tmp}/s")),
    ("plan.json", ("export", "{dir}", "--formats", "kml", "--out", "{tmp}/e")),
    ("mission.waypoints", ("upload", "{dir}/mission.waypoints", "--to", "udpout:127.0.0.1:9", "--timeout", "1")),
    ("mission.plan", ("upload", "{dir}/mission.plan", "--to", "udpout:127.0.0.1:9", "--timeout", "1")),
])
def test_a_broken_copy_of_our_own_file_is_refused_from_its_type_or_size(plan_dir, tmp_path, kind, name, command):
    folder = tmp_path / "plan"
    shutil.copytree(plan_dir, folder)
    _broken(folder / name, kind)
    began = time.monotonic()
    ran = invoke(*[part.format(dir=folder, tmp=tmp_path) for part in command])
    took = time.monotonic() - began
    lines = reported(ran.stderr)
    assert ran.returncode == 2 and ran.escaped is None and len(lines) == 1, (ran.stderr, ran.escaped)
    assert name in lines[0] and ("regular file" in lines[0] if kind != "a sparse giant" else "bytes" in lines[0])
    assert took < 20  # refused from the file's type or size, not after reading gigabytes


def test_a_mission_file_that_is_a_device_is_refused(tmp_path):
    os.symlink("/dev/zero", tmp_path / "mission.toml")
    ran = invoke("plan", tmp_path / "mission.toml", "--out", tmp_path / "o")
    assert ran.returncode == 2 and "regular file" in ran.stderr and not (tmp_path / "o").exists()


def test_a_product_declaring_a_huge_axis_is_refused_from_its_header(tmp_path):
    """A currents file whose latitude axis claims 3 million values (the values never written: the file is small)
    is refused before its coordinates are read."""
    path = tmp_path / "huge.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lat", 3_000_000)
        ds.createDimension("lon", 8)
        ds.createVariable("lat", "f8", ("lat",), chunksizes=(1024,))
        ds.createVariable("lon", "f8", ("lon",))[:] = np.linspace(122, 124, 8)
        ds.createVariable("u", "f4", ("lat", "lon"), chunksizes=(1024, 8))
        ds.createVariable("v", "f4", ("lat", "lon"), chunksizes=(1024, 8))
    assert path.stat().st_size < 1_000_000
    ran = invoke("plan", "--currents", path, "--bathymetry", DATA / "etopo5_taiwan.cdf", "--bbox", "122,21,124,24",
                 "--start", "21.5,122.8", "--goal", "23.5,123.3", "--out", tmp_path / "o")
    lines = reported(ran.stderr)
    assert ran.returncode == 2 and ran.escaped is None and len(lines) == 1, ran.stderr
    assert "3,000,000 values along 'lat'" in lines[0] and not (tmp_path / "o").exists()
