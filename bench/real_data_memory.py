"""Peak memory of planning from Copernicus-layout files at 1 km: a 1000 km × 1000 km box, and a basin.

1. A global 1/12° file in the Copernicus GLOBAL_ANALYSISFORECAST_PHY_001_024 layout — uo/vo packed int16,
   50 depth levels, 2041 × 4320 — with the depth average to 200 m: only the box may be read from disk.
2. A regional hourly file in the same layout (surface, 241 snapshots over 10 days), planned with
   --time-varying through the whole window: every snapshot regridded onto the 1 km cells.
3. A basin: 43° × 43° of the Atlantic (about 4 800 km a side, 23 M cells at 1 km) from one 1/12° snapshot and a
   1-minute GEBCO-layout bathymetry, corner to corner.
4. The same basin from a bathymetry at GEBCO's own 15" (11 040 × 11 040 samples, 122 M): read a block of rows at
   a time, so its peak stays that of case 3.

Writes the files once into --work (default a temporary folder), with a GEBCO-layout bathymetry, runs
`glidermission plan` on them as a user would and reads the child's own peak resident memory (VmHWM).

    python bench/real_data_memory.py [--work DIR]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import netCDF4
import numpy as np

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import layouts  # noqa: E402

PROBE = """
import re, runpy, sys
sys.argv = ["glidermission", *sys.argv[1:]]
try:
    runpy.run_module("glidermission", run_name="__main__")
finally:
    print("VmHWM", re.search(r"VmHWM:\\s+(\\d+)", open("/proc/self/status").read()).group(1), file=sys.stderr)
"""
BBOX = (125.0, 20.5, 135.0, 29.5)  # about 1000 km × 1000 km
SURFACE = np.array([0.494025])  # the top depth level of the Copernicus products, m


def global_copernicus(path: Path) -> None:
    lat = np.linspace(-80.0, 90.0, 2041)
    lon = np.linspace(-180.0, 179.9167, 4320)
    depths = np.geomspace(0.494025, 5727.917, 50)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        _axes(ds, np.array([579144.0]), depths, lat, lon)
        lon2, lat2 = np.meshgrid(lon, lat)
        surface_u = 0.4 * np.sin(np.radians(lon2) * 3) * np.cos(np.radians(lat2) * 2)
        surface_v = 0.3 * np.cos(np.radians(lon2) * 2) * np.sin(np.radians(lat2) * 3)
        for name, std, surface in (("uo", "eastward_sea_water_velocity", surface_u),
                                   ("vo", "northward_sea_water_velocity", surface_v)):
            var = _velocity(ds, name, std, chunksizes=(1, 1, 512, 512))
            for k, z in enumerate(depths):
                var[0, k] = surface * np.exp(-z / 1000.0)


def _axes(ds, hours: np.ndarray, depths: np.ndarray, lat: np.ndarray, lon: np.ndarray) -> None:
    """The Copernicus axes: time (hours since 1950), depth levels, latitude, longitude."""
    for name, n in (("time", hours.size), ("depth", depths.size), ("latitude", lat.size), ("longitude", lon.size)):
        ds.createDimension(name, n)
    ds.createVariable("time", "f8", ("time",))[:] = hours
    ds["time"].units = "hours since 1950-01-01"
    ds.createVariable("depth", "f4", ("depth",))[:] = depths
    ds["depth"].positive = "down"
    ds["depth"].units = "m"
    ds.createVariable("latitude", "f4", ("latitude",))[:] = lat
    ds["latitude"].units = "degrees_north"
    ds.createVariable("longitude", "f4", ("longitude",))[:] = lon
    ds["longitude"].units = "degrees_east"


def _velocity(ds, name: str, standard_name: str, **chunking):
    """A velocity variable as Copernicus packs it: int16 counts of 0.61 mm/s over (time, depth, lat, lon)."""
    var = ds.createVariable(name, "i2", ("time", "depth", "latitude", "longitude"), fill_value=-32767, zlib=True,
                            complevel=1, **chunking)
    var.scale_factor = 0.0006103702
    var.add_offset = 0.0
    var.units = "m s-1"
    var.standard_name = standard_name
    return var


def hourly_copernicus(path: Path, days: int = 10) -> None:
    """Surface currents every hour for `days` days over 15–35°N, 120–140°E, a front drifting with time."""
    lat = np.arange(15.0, 35.0 + 1e-6, 1 / 12)
    lon = np.arange(120.0, 140.0 + 1e-6, 1 / 12)
    hours = 579144.0 + np.arange(days * 24 + 1)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        _axes(ds, hours, SURFACE, lat, lon)
        lon2, lat2 = np.meshgrid(lon, lat)
        for name, std in (("uo", "eastward_sea_water_velocity"), ("vo", "northward_sea_water_velocity")):
            var = _velocity(ds, name, std, chunksizes=(1, 1, lat.size, lon.size))
            for i in range(hours.size):
                front = 25.0 + 3.0 * np.sin(2 * np.pi * i / 240.0)
                jet = np.exp(-((lat2 - front) / 1.5) ** 2)
                var[i, 0] = (0.8 * jet + 0.1 * np.sin(np.radians(lon2) * 7)) if name == "uo" else \
                    0.2 * jet * np.cos(np.radians(lon2) * 5)


def basin_copernicus(path: Path) -> None:
    """One surface snapshot at 1/12° over 20°S–25°N, 45°W–0° (an Atlantic basin): a meandering zonal jet."""
    lat = np.arange(-20.0, 25.0 + 1e-6, 1 / 12)
    lon = np.arange(-45.0, 0.0 + 1e-6, 1 / 12)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        _axes(ds, np.array([579144.0]), SURFACE, lat, lon)
        lon2, lat2 = np.meshgrid(lon, lat)
        jet = np.exp(-((lat2 - 5 - 4 * np.sin(np.radians(lon2) * 8)) / 2.0) ** 2)
        for name, std, values in (("uo", "eastward_sea_water_velocity", 0.6 * jet + 0.1 * np.sin(np.radians(lat2) * 9)),
                                  ("vo", "northward_sea_water_velocity", 0.15 * np.cos(np.radians(lon2) * 6))):
            _velocity(ds, name, std)[0, 0] = values


def _run(cmd: list[str]) -> tuple[float, float, str]:
    began = time.perf_counter()
    # the grid is built every time: a grid cached by an earlier run would hide the cost being measured
    done = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, GLIDERMISSION_CACHE="off"))
    elapsed = time.perf_counter() - began
    if done.returncode != 0:
        raise SystemExit(done.stdout + done.stderr)
    return int(re.search(r"VmHWM (\d+)", done.stderr).group(1)) / 1024, elapsed, done.stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, help="folder to keep the generated files in")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        currents = work / "cmems_global_phy_001_024.nc"
        bathy = work / "gebco_2024_n30_s20_w124_e136.nc"
        if not currents.exists():
            began = time.perf_counter()
            global_copernicus(currents)
            print(f"wrote {currents.name}: {currents.stat().st_size / 1e6:.0f} MB on disk "
                  f"({2041 * 4320 * 50 * 2 * 2 / 1e9:.2f} GB unpacked) in {time.perf_counter() - began:.0f} s")
        if not bathy.exists():
            layouts.gebco(bathy, lambda la, lo: 3000.0 + 0 * la, lat=(20.0, 30.0), lon=(124.0, 136.0), arcsec=30.0)
        cmd = [sys.executable, "-c", PROBE, "plan", "--currents", str(currents), "--bathymetry", str(bathy),
               "--bbox", ",".join(map(str, BBOX)), "--cell-size", "1000", "--current-depth", "mean:200",
               "--start", "21.0,125.5", "--goal", "29.0,134.5", "--speed", "0.5", "--out", str(work / "out"),
               "--formats", "json"]
        peak, elapsed, said = _run(cmd)
        print(said)
        print(f"one snapshot of the global file: peak memory {peak:.0f} MB, wall time {elapsed:.1f} s "
              "(target: under 2048 MB)")
        hourly = work / "cmems_hourly_10_days.nc"
        if not hourly.exists():
            hourly_copernicus(hourly)
        cmd = [sys.executable, "-c", PROBE, "plan", "--currents", str(hourly), "--bathymetry", str(bathy),
               "--bbox", ",".join(map(str, BBOX)), "--cell-size", "1000", "--time-varying", "--start", "21.0,125.5",
               "--goal", "29.0,134.5", "--speed", "0.5", "--out", str(work / "out-tv"), "--formats", "json"]
        peak, elapsed, said = _run(cmd)
        print(said)
        print(f"10 days hourly, time-varying: peak memory {peak:.0f} MB, wall time {elapsed:.1f} s "
              "(target: under 2048 MB)")
        basin = work / "cmems_atlantic_basin.nc"
        if not basin.exists():
            basin_copernicus(basin)
        for arcsec in (60.0, 15.0):
            basin_bathy = work / f"gebco_atlantic_basin_{arcsec:g}s.nc"
            if not basin_bathy.exists():
                layouts.gebco(basin_bathy, lambda la, lo: 4000.0 + 500 * np.sin(np.radians(la) * 20) *
                              np.cos(np.radians(lo) * 15), lat=(-20.5, 25.5), lon=(-45.5, 0.5), arcsec=arcsec)
            cmd = [sys.executable, "-c", PROBE, "plan", "--currents", str(basin), "--bathymetry", str(basin_bathy),
                   "--bbox", "-44,-19,-1,24", "--cell-size", "1000", "--start", "20,-40", "--goal", "-15,-5",
                   "--out", str(work / f"out-basin-{arcsec:g}s"), "--formats", "json"]
            peak, elapsed, said = _run(cmd)
            print(said)
            print(f"an Atlantic basin at 1 km from the files, bathymetry every {arcsec:g}\": peak memory "
                  f"{peak:.0f} MB, wall time {elapsed:.1f} s (target: under 6144 MB)")


if __name__ == "__main__":
    main()
