"""Generate the bundled demo data: the Kuroshio east of Taiwan over the real seabed.

The bathymetry is real: NOAA's ETOPO5 cut around Taiwan (`etopo5_taiwan.cdf`, exactly as Debian's
ferret-datasets ships it), copied beside the currents. The currents are invented but shaped like the region:
a 1.2 m/s jet hugging Taiwan's east coast and turning north-east past Yonaguni along the shelf break, eddies
drifting west in the Philippine Sea. They are written as two daily files in the OSCAR v2.0 layout at the
product's 0.25° (26 January and 5 February 2016, the paper's dates), with the product's coastal gap: no value
at a sample within one product cell (0.25°) of ETOPO5's land.

    python scripts/make_demo.py [PATH/TO/etopo5_taiwan.cdf]
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import netCDF4
import numpy as np
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import layouts  # noqa: E402

OUT = ROOT / "src" / "glidermission" / "missions" / "data"
ETOPO5 = ROOT.parent / "shared" / "data" / "etopo5_taiwan.cdf"
KM_PER_DEG = 111.2
STEP = 0.25  # OSCAR v2.0's grid, degrees
LAT = np.arange(19.0, 28.001, STEP)
LON = np.arange(118.0, 127.001, STEP)

# (lon, lat) of the jet axis, south to north
AXIS = np.array([(122.15, 19.5), (122.0, 21.0), (121.95, 22.0), (122.0, 23.0), (122.25, 23.9), (122.8, 24.6),
                 (123.6, 25.2), (124.6, 25.8), (126.5, 26.8)])


def _local_km(lat, lon, lat0, lon0):
    return (lon - lon0) * KM_PER_DEG * np.cos(np.radians(lat0)), (lat - lat0) * KM_PER_DEG


def _jet(lat, lon, shift):
    """Speed 1.2 m/s on the axis, Gaussian across it (35 km), along the local tangent."""
    axis = AXIS + np.array([shift, 0.0])
    best = np.full(lat.shape, np.inf)
    tx = np.zeros(lat.shape)
    ty = np.zeros(lat.shape)
    for (x0, y0), (x1, y1) in zip(axis[:-1], axis[1:]):
        ax, ay = _local_km(y1, x1, y0, x0)
        px, py = _local_km(lat, lon, y0, x0)
        t = np.clip((px * ax + py * ay) / (ax * ax + ay * ay), 0, 1)
        d = np.hypot(px - t * ax, py - t * ay)
        closer = d < best
        best = np.where(closer, d, best)
        norm = np.hypot(ax, ay)
        tx = np.where(closer, ax / norm, tx)
        ty = np.where(closer, ay / norm, ty)
    speed = 1.2 * np.exp(-((best / 35.0) ** 2))
    return speed * tx, speed * ty


def _eddies(lat, lon, drift):
    east = np.zeros(lat.shape)
    north = np.zeros(lat.shape)
    for lon0, lat0, radius_km, peak in ((124.2, 22.0, 70, -0.45), (125.2, 23.4, 60, 0.35), (123.4, 20.8, 50, 0.3),
                                        (125.6, 21.2, 80, -0.3)):
        x, y = _local_km(lat, lon, lat0, lon0 - drift)
        r = np.hypot(x, y)
        # solid-body core, decaying outside: peak speed at the radius
        speed = peak * (r / radius_km) * np.exp(0.5 * (1 - (r / radius_km) ** 2))
        with np.errstate(invalid="ignore", divide="ignore"):
            east += np.where(r > 0, -speed * y / r, 0.0)
            north += np.where(r > 0, speed * x / r, 0.0)
    return east, north


def coastal_gap(etopo5: Path):
    """Where the product has no value: within one product cell of ETOPO5's land (height ≥ 0)."""
    with netCDF4.Dataset(etopo5) as ds:
        height = np.ma.filled(ds["ROSE"][:].astype(float), np.nan)
        lon, lat = ds["ETOPO05_X"][:], ds["ETOPO05_Y"][:]
    lat2, lon2 = np.meshgrid(lat, lon, indexing="ij")
    land = ~(height < 0)

    def km(la, lo):
        return np.stack([lo * KM_PER_DEG * np.cos(np.radians(23.5)), la * KM_PER_DEG], axis=-1)

    tree = cKDTree(km(lat2[land], lon2[land]))

    def gap(la, lo):
        dist, _ = tree.query(km(la.ravel(), lo.ravel()))
        return (dist <= STEP * KM_PER_DEG).reshape(la.shape)

    return gap


def currents(day: int, gap):
    """The field of the given day (0 = 26 Jan 2016): eddies drift west, the jet shifts a little."""

    def field(lat, lon):
        je, jn = _jet(lat, lon, shift=0.02 * day)
        ee, en = _eddies(lat, lon, drift=0.03 * day)
        missing = gap(lat, lon)
        return np.where(missing, np.nan, je + ee), np.where(missing, np.nan, jn + en)

    return field


def main() -> None:
    source = Path(sys.argv[1]) if len(sys.argv) > 1 else ETOPO5
    OUT.mkdir(parents=True, exist_ok=True)
    bathymetry = OUT / source.name
    shutil.copyfile(source, bathymetry)
    print("copied", bathymetry, bathymetry.stat().st_size // 1024, "KiB")
    gap = coastal_gap(bathymetry)
    for stamp, day in (("20160126", 0), ("20160205", 10)):
        target = OUT / f"oscar_currents_final_{stamp}.nc"
        layouts.oscar_v2(target, currents(day, gap), day=9521.0 + day, calendar="standard", lat=LAT, lon=LON)
        print("wrote", target, target.stat().st_size // 1024, "KiB")


if __name__ == "__main__":
    main()
