"""Values no sea has: an undeclared fill value, corrupt bytes or wrong units, refused with where they are."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InputFileError

MAX_CURRENT_MPS = 10.0  # the strongest tidal races run at about 5 m/s
MAX_DEPTH_M = 11_000.0  # the Challenger Deep is about 10,935 m
MAX_HEIGHT_M = 9_000.0  # land above the sea, for elevation products


def check_currents(u: np.ndarray, v: np.ndarray, where: Callable[[tuple[int, ...]], str], source: str,
                   units: str = "m/s") -> None:
    """Refuse a current faster than any in the ocean, naming the first place it occurs."""
    with np.errstate(invalid="ignore", over="ignore"):
        speed = np.hypot(u, v)
        bad = np.abs(u) > MAX_CURRENT_MPS
        bad |= np.abs(v) > MAX_CURRENT_MPS
        bad |= speed > MAX_CURRENT_MPS
    if not bad.any():
        return
    at = tuple(int(i) for i in np.argwhere(bad)[0])
    value = float(speed[at]) if np.isfinite(speed[at]) else float(max(abs(u[at]), abs(v[at])))
    share = bad.mean() * 100
    if value < 1000 * MAX_CURRENT_MPS and share > 1:
        why = f"the values look like cm/s although the file says '{units}'; fix the units attribute"
    else:
        why = "an undeclared fill value or corrupt data; declare fill values as _FillValue (or NaN) or fix the file"
    raise InputFileError(f"{source}: a current of {value:.6g} m/s at {where(at)} is implausible (no ocean current "
                         f"exceeds {MAX_CURRENT_MPS:g} m/s; {share:.3g}% of the values do): {why}")


def check_depth(depth: np.ndarray, where: Callable[[tuple[int, ...]], str], source: str) -> None:
    """Refuse a depth deeper than the deepest ocean (or land higher than any mountain)."""
    with np.errstate(invalid="ignore"):
        bad = (depth > MAX_DEPTH_M) | (depth < -MAX_HEIGHT_M)
    if not bad.any():
        return
    at = tuple(int(i) for i in np.argwhere(bad)[0])
    raise InputFileError(f"{source}: a depth of {float(depth[at]):.6g} m at {where(at)} is implausible (the deepest "
                         f"ocean is about {MAX_DEPTH_M:,.0f} m): an undeclared fill value or corrupt data; declare "
                         "fill values as _FillValue (or NaN) or fix the file")


def at_latlon(lat: np.ndarray, lon: np.ndarray) -> Callable[[tuple[int, ...]], str]:
    """Where a bad value is, in the words of a product on latitude and longitude."""
    return lambda at: f"latitude {float(lat[at[-2]]):.4f}, longitude {float(lon[at[-1]]):.4f}"


def at_cell(at: tuple[int, ...]) -> str:
    """Where a bad value is, in the words of a grid-map file."""
    return f"cell {at[-1]},{at[-2]}" + (f" of snapshot {at[0]}" if len(at) == 3 else "")
