"""Peak memory of planning a 1000 km × 1000 km box at 1 km from a global-sized Copernicus-layout file.

Writes (once, into --work, default a temporary folder) a global 1/12° file in the Copernicus
GLOBAL_ANALYSISFORECAST_PHY_001_024 layout — uo/vo packed int16, 50 depth levels, 2041 × 4320 —
and a GEBCO-layout regional bathymetry, then runs `glidermission plan` on them as a user would and
reads the child's own peak resident memory (VmHWM). Only the box may be read from disk.

    python bench/real_data_memory.py [--work DIR]
"""

from __future__ import annotations

import argparse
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


def global_copernicus(path: Path) -> None:
    lat = np.linspace(-80.0, 90.0, 2041)
    lon = np.linspace(-180.0, 179.9167, 4320)
    depths = np.geomspace(0.494025, 5727.917, 50)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        for name, n in (("time", 1), ("depth", 50), ("latitude", lat.size), ("longitude", lon.size)):
            ds.createDimension(name, n)
        ds.createVariable("time", "f8", ("time",))[:] = [579144.0]
        ds["time"].units = "hours since 1950-01-01"
        ds.createVariable("depth", "f4", ("depth",))[:] = depths
        ds["depth"].positive = "down"
        ds["depth"].units = "m"
        ds.createVariable("latitude", "f4", ("latitude",))[:] = lat
        ds["latitude"].units = "degrees_north"
        ds.createVariable("longitude", "f4", ("longitude",))[:] = lon
        ds["longitude"].units = "degrees_east"
        lon2, lat2 = np.meshgrid(lon, lat)
        surface_u = 0.4 * np.sin(np.radians(lon2) * 3) * np.cos(np.radians(lat2) * 2)
        surface_v = 0.3 * np.cos(np.radians(lon2) * 2) * np.sin(np.radians(lat2) * 3)
        for name, std, surface in (("uo", "eastward_sea_water_velocity", surface_u),
                                   ("vo", "northward_sea_water_velocity", surface_v)):
            var = ds.createVariable(name, "i2", ("time", "depth", "latitude", "longitude"), fill_value=-32767,
                                    zlib=True, complevel=1, chunksizes=(1, 1, 512, 512))
            var.scale_factor = 0.0006103702
            var.add_offset = 0.0
            var.units = "m s-1"
            var.standard_name = std
            for k, z in enumerate(depths):
                var[0, k] = surface * np.exp(-z / 1000.0)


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
        began = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True)
        elapsed = time.perf_counter() - began
        if done.returncode != 0:
            raise SystemExit(done.stdout + done.stderr)
        peak = int(re.search(r"VmHWM (\d+)", done.stderr).group(1)) / 1024
        print(done.stdout.strip())
        print(f"peak memory {peak:.0f} MB, wall time {elapsed:.1f} s (target: under 2048 MB)")


if __name__ == "__main__":
    main()
