"""The kernels Python calls are compiled ahead of time (ahead_of_time.py): the demo plan then loads none of numba's
JIT kernels, and plans exactly as the JIT does; a call whose arguments are not of the compiled types goes to the JIT
(the compiled function would trust them and crash)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import linkkit
import numpy as np
import pytest

from glidermission import ahead_of_time, kernel_cache
from glidermission.plan.astar import walk_parents

pytestmark = pytest.mark.skipif(not (shutil.which("cc") or shutil.which("gcc")), reason="no C compiler here")


def plan(out, **env: str) -> subprocess.CompletedProcess:
    done = subprocess.run([sys.executable, "-m", "glidermission", "plan", "--out", str(out)], capture_output=True,
                          text=True, timeout=600, env=dict(os.environ, PYTHONWARNINGS="ignore", **env))
    assert done.returncode == 0, done.stderr
    return done


def without_runtimes(value):
    if isinstance(value, dict):
        return {k: without_runtimes(v) for k, v in value.items() if k != "runtime_s"}
    if isinstance(value, list):
        return [without_runtimes(v) for v in value]
    return value


def test_the_demo_plans_on_compiled_kernels_alone_and_as_the_jit_plans(tmp_path):
    plan(tmp_path / "first")  # builds what is not built yet
    folder = ahead_of_time._folder()
    assert folder is not None and folder.is_dir()
    records = [json.loads(p.read_text()) for p in folder.glob("*.json")]
    assert records and not [r["failed"] for r in records if "failed" in r]
    compiled = plan(tmp_path / "compiled", NUMBA_DEBUG_CACHE="1")
    assert "[cache]" not in compiled.stdout + compiled.stderr  # numba neither loaded nor compiled a kernel

    jit_kernels = str(kernel_cache.folder())
    without = plan(tmp_path / "no-compiler", CC="false", XDG_CACHE_HOME=str(tmp_path / "cache"),
                   NUMBA_CACHE_DIR=jit_kernels, NUMBA_DEBUG_CACHE="1")  # no C compiler: numba's JIT serves
    assert "[cache] data" in without.stdout + without.stderr
    records = [json.loads(p.read_text()) for p in (tmp_path / "cache").rglob("aot-*/*.json")]
    assert records and all(r["extension"] is None and "compiler" in r["failed"] for r in records), records
    nowhere = tmp_path / "not-a-folder"
    nowhere.write_text("")  # the kernel folder cannot be made: numba's JIT serves every kernel
    jit = plan(tmp_path / "jit", XDG_CACHE_HOME=str(nowhere), NUMBA_CACHE_DIR=jit_kernels, NUMBA_DEBUG_CACHE="1")
    assert "[cache] data" in jit.stdout + jit.stderr

    a = without_runtimes(json.loads((tmp_path / "compiled" / "plan.json").read_text()))
    for other in ("no-compiler", "jit"):
        assert without_runtimes(json.loads((tmp_path / other / "plan.json").read_text())) == a
        for name in ("mission.waypoints", "plan.geojson"):
            assert (tmp_path / "compiled" / name).read_bytes() == (tmp_path / other / name).read_bytes()


def walked(parent: np.ndarray, start: int, goal: int) -> list[int]:
    chain = [goal]
    while chain[-1] != start:
        chain.append(int(parent[chain[-1]]))
    return chain[::-1]


def test_arguments_of_other_types_go_to_the_jit():
    rng = np.random.default_rng(3)
    n = 400
    order = rng.permutation(n)
    parent = np.full(n, -1, dtype=np.int32)
    parent[order[1:]] = order[:-1]  # one chain through every node, in a random order
    start, goal = int(order[0]), int(order[-1])
    expected = walked(parent, start, goal)
    assert walk_parents(parent, start, goal).tolist() == expected
    assert walk_parents._functions, "the compiled module was not loaded"
    assert walk_parents(parent.astype(np.int64), start, goal).tolist() == expected  # i8: not the compiled i4
    spread = np.zeros(2 * n, dtype=np.int32)
    spread[::2] = parent
    assert walk_parents(spread[::2], start, goal).tolist() == expected  # not contiguous
    assert walk_parents(parent, np.int64(start), goal).tolist() == expected
    taken = {(str(signature[0].dtype), signature[0].layout) for signature in walk_parents.jit.signatures}
    assert {("int64", "C"), ("int32", "A")} <= taken  # the two calls the compiled function could not take


def test_the_vehicle_has_its_kernels_built_before_it_listens(tmp_path):
    """A first-use build takes tens of seconds: made in flight, it would stall the vehicle's link mid-upload."""
    out = tmp_path / "plan"
    plan(out)
    cache = tmp_path / "cache"  # no kernels built yet
    env = dict(os.environ, XDG_CACHE_HOME=str(cache), NUMBA_CACHE_DIR=str(kernel_cache.folder()))
    port = linkkit.free_port()
    listen = f"udpin:127.0.0.1:{port}"
    vehicle = subprocess.Popen([sys.executable, "-m", "glidermission", "vehicle", "--listen", listen],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert "simulated glider" in vehicle.stdout.readline()  # it listens
        built = {key.split(":")[0] for p in cache.rglob("aot-*/*.json") for key in json.loads(p.read_text())["kernels"]}
        assert {"glidermission.travel.glide.fly_cycle", "glidermission.ocean.sample.current_at"} <= built
        upload = subprocess.run([sys.executable, "-m", "glidermission", "upload", str(out), "--to",
                                 f"udpout:127.0.0.1:{port}"], capture_output=True, text=True, timeout=120, env=env)
    finally:
        vehicle.terminate()
        vehicle.communicate(timeout=20)
    assert upload.returncode == 0, upload.stderr
