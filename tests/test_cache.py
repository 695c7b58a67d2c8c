"""Grids built from products are kept for the next run on the same inputs, and never outlive a changed file."""

from __future__ import annotations

import json
import os
import shutil

from conftest import invoke

from glidermission.resources import bundled

DATA = bundled("data")
OSCAR = DATA / "oscar_currents_final_20160126.nc"
ETOPO5 = DATA / "etopo5_taiwan.cdf"


def plan(tmp_path, currents, out):
    ran = invoke("plan", "--currents", currents, "--bathymetry", ETOPO5, "--bbox", "122,21,124,24", "--start",
                 "21.5,122.8", "--goal", "23.5,123.3", "--cell-size", "4000", "--formats", "json", "--out",
                 tmp_path / out)
    assert ran.returncode == 0, ran.stderr
    return json.loads((tmp_path / out / "plan.json").read_text())


def test_a_second_run_reads_the_cached_grid_and_plans_the_same(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("GLIDERMISSION_CACHE", "off")
    fresh = plan(tmp_path, OSCAR, "fresh")
    assert not cache.exists()
    monkeypatch.setenv("GLIDERMISSION_CACHE", str(cache))
    first = plan(tmp_path, OSCAR, "first")
    entries = list(cache.glob("grid-*.nc"))
    assert len(entries) == 1
    stamp = entries[0].stat().st_mtime_ns
    os.utime(entries[0], ns=(stamp - 10**9, stamp - 10**9))
    second = plan(tmp_path, OSCAR, "second")
    assert entries[0].stat().st_mtime_ns > stamp - 10**9  # read, so kept as recently used
    for doc in (first, second):
        assert doc["travel_time_s"] == fresh["travel_time_s"] and doc["path_cells"] == fresh["path_cells"]
    assert (tmp_path / "first" / "grid.nc").read_bytes() == (tmp_path / "fresh" / "grid.nc").read_bytes()
    for run in ("first", "second"):  # the entry written, then read: both plan folders have it copied
        assert (tmp_path / run / "grid.nc").read_bytes() == entries[0].read_bytes()


def test_a_changed_input_file_is_read_again(tmp_path, monkeypatch):
    monkeypatch.setenv("GLIDERMISSION_CACHE", str(tmp_path / "cache"))
    currents = tmp_path / "oscar.nc"
    shutil.copy(OSCAR, currents)
    plan(tmp_path, currents, "a")
    import netCDF4

    with netCDF4.Dataset(currents, "a") as ds:  # the same file name, another forecast
        ds["u"][:] = ds["u"][:] * 0.5
    halved = plan(tmp_path, currents, "b")
    assert len(list((tmp_path / "cache").glob("grid-*.nc"))) == 2
    monkeypatch.setenv("GLIDERMISSION_CACHE", "off")
    assert halved["travel_time_s"] == plan(tmp_path, currents, "c")["travel_time_s"]


def test_an_entry_is_used_only_as_sealed_and_files_of_the_users_are_never_deleted(tmp_path, monkeypatch):
    """The seal beside an entry is checked against its content with hashlib: a replaced entry (a plausible grid of
    another build) is built again; the user's own grid-*.nc files in the cache folder are neither read nor
    deleted when the cache prunes itself."""
    import hashlib

    cache = tmp_path / "cache"
    cache.mkdir()
    theirs = []
    for k in range(12):  # a folder of the user's own grids, named as entries are
        path = cache / f"grid-{k:032x}.nc"
        path.write_bytes(b"the user's grid %d" % k)
        theirs.append(path)
    monkeypatch.setenv("GLIDERMISSION_CACHE", str(cache))
    first = plan(tmp_path, OSCAR, "first")
    ours = [p for p in cache.glob("grid-*.nc") if p not in theirs]
    assert len(ours) == 1
    seal = json.loads((cache / (ours[0].name + ".seal")).read_text())
    assert seal["sha256"] == hashlib.sha256(ours[0].read_bytes()).hexdigest()
    other = plan(tmp_path, ETOPO5.parent / "oscar_currents_final_20160205.nc", "other")  # another build
    entry = next(p for p in cache.glob("grid-*.nc") if p not in theirs and p != ours[0])
    shutil.copy(entry, ours[0])  # poisoned: a valid grid, but not this build's
    again = plan(tmp_path, OSCAR, "again")
    assert again["travel_time_s"] == first["travel_time_s"] != other["travel_time_s"]
    assert json.loads((cache / (ours[0].name + ".seal")).read_text())["sha256"] == hashlib.sha256(
        ours[0].read_bytes()).hexdigest()  # built again and sealed anew
    assert all(p.read_bytes() == b"the user's grid %d" % k for k, p in enumerate(theirs))
