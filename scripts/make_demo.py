"""Generate the bundled demo data: the Kuroshio east of Taiwan, from an analytic field.

Writes two daily current files in the OSCAR v2.0 layout (26 January and 5 February 2016, the
paper's dates) and a regional bathymetry file in the GEBCO 2024 layout into
src/glidermission/missions/data/. The field is invented but shaped like the region: a 1.2 m/s jet
hugging Taiwan's east coast and turning north-east past Yonaguni, eddies drifting west in the
Philippine Sea, Taiwan and the southern Ryukyu islands, a steep slope, the East China Sea shelf,
the Okinawa Trough and a seamount bank on the way.

    python scripts/make_demo.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import layouts  # noqa: E402

OUT = ROOT / "src" / "glidermission" / "missions" / "data"
KM_PER_DEG = 111.2

# (lon, lat) of the jet axis, south to north
AXIS = np.array([(122.15, 19.5), (122.0, 21.0), (121.95, 22.0), (122.0, 23.0), (122.25, 23.9), (122.8, 24.6),
                 (123.6, 25.2), (124.6, 25.8), (126.5, 26.8)])
ISLANDS = [  # lon, lat, radius in degrees
    (121.55, 22.05, 0.05), (121.49, 22.66, 0.03), (123.0, 24.46, 0.06), (123.82, 24.33, 0.12),
    (124.17, 24.43, 0.10), (123.78, 24.06, 0.03), (121.9, 20.45, 0.05), (125.3, 24.78, 0.08),
]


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


def land_and_coast_km(lat, lon):
    """Land mask and distance to the nearest coast (km)."""
    # Taiwan as a rotated ellipse
    x, y = _local_km(lat, lon, 23.65, 120.95)
    a = np.radians(18.0)
    xr = x * np.cos(a) - y * np.sin(a)
    yr = x * np.sin(a) + y * np.cos(a)
    ell = np.hypot(xr / 72.0, yr / 195.0)
    coast = (ell - 1.0) * 72.0
    for lon0, lat0, r in ISLANDS:
        ix, iy = _local_km(lat, lon, lat0, lon0)
        coast = np.minimum(coast, np.hypot(ix, iy) - r * KM_PER_DEG)
    return coast <= 0, coast


def depth(lat, lon):
    land, coast = land_and_coast_km(lat, lon)
    deep = 5200.0 - 1800.0 * np.clip((lat - 23.0) / 2.0, 0, 1)  # Philippine Sea to the Okinawa Trough
    d = np.minimum(deep, 40.0 + 110.0 * np.maximum(coast, 0.0))
    shelf = (lat > 25.0) & (lon < 122.8 - 0.8 * (lat - 25.0))  # East China Sea shelf
    d = np.where(shelf, np.minimum(d, 110.0 + 60.0 * (lat - 25.0)), d)
    bx, by = _local_km(lat, lon, 22.6, 122.32)  # a seamount bank on the way, 250 m at the crest
    d = np.minimum(d, 250.0 + 3000.0 * (np.hypot(bx, by) / 45.0) ** 2)
    return np.where(land, -50.0 - 20.0 * np.maximum(-coast, 0.0), d)


def currents(day: int):
    """The field of the given day (0 = 26 Jan 2016): eddies drift west, the jet shifts a little."""

    def field(lat, lon):
        je, jn = _jet(lat, lon, shift=0.02 * day)
        ee, en = _eddies(lat, lon, drift=0.03 * day)
        land, _ = land_and_coast_km(lat, lon)
        return np.where(land, np.nan, je + ee), np.where(land, np.nan, jn + en)

    return field


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    lat = np.arange(20.0, 27.001, 0.05)
    lon = np.arange(120.0, 126.001, 0.05)
    for stamp, day in (("20160126", 0), ("20160205", 10)):
        target = OUT / f"oscar_currents_final_{stamp}.nc"
        layouts.oscar_v2(target, currents(day), day=9521.0 + day, calendar="standard", lat=lat, lon=lon)
        print("wrote", target, target.stat().st_size // 1024, "KiB")
    target = OUT / "gebco_2024_n27.0_s20.0_w120.0_e126.0.nc"
    layouts.gebco(target, depth, lat=(20.0, 27.0), lon=(120.0, 126.0), arcsec=30.0)
    print("wrote", target, target.stat().st_size // 1024, "KiB")


if __name__ == "__main__":
    main()
