"""The velocity model against the paper's quadratic solved by numpy, and the heading it implies."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from glidermission.plan.moves import neighbourhood
from glidermission.plan.velocity import ground_speed

MOVE_DX, MOVE_DY = neighbourhood(8).dx, neighbourhood(8).dy

speeds = st.floats(min_value=0.0, max_value=3.0, allow_nan=False)
angles = st.floats(min_value=0.0, max_value=2 * math.pi, allow_nan=False)


@settings(max_examples=400, deadline=None)
@given(current=speeds, theta_c=angles, vg=st.floats(min_value=0.05, max_value=1.5), k=st.integers(0, 7))
def test_ground_speed_is_the_larger_positive_root(current, theta_c, vg, k):
    theta = math.radians(45 * k)
    roots = np.roots([1.0, -2.0 * current * math.cos(theta_c - theta), current**2 - vg**2])
    real = [r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 1e-12]
    u, v = current * math.cos(theta_c), current * math.sin(theta_c)
    length = math.hypot(MOVE_DX[k], MOVE_DY[k])
    got = ground_speed(u, v, MOVE_DX[k] / length, MOVE_DY[k] / length, vg)
    tangent = abs(abs(current * math.sin(theta_c - theta)) - vg) < 1e-9  # rounding may go either way here
    if not real or got < 0:
        assert (not real and got < 0) or tangent
        return
    # Where the discriminant is near zero a root moves by sqrt(rounding): with |Vc| = Vg and the move across the
    # current, u and v rounded from (current, theta_c) leave the root half of its 4e-9 m/s (sqrt(eps) ~ 1.5e-8).
    near = 2e-8 * max(current, vg)
    assert math.isclose(got, max(real), rel_tol=1e-7, abs_tol=near)
    # the velocity triangle closes: the water-relative velocity that makes good `got` along the move is Vg long
    through_water = got * np.array([MOVE_DX[k], MOVE_DY[k]]) / length - np.array([u, v])
    assert math.isclose(float(np.hypot(*through_water)), vg, rel_tol=1e-7, abs_tol=near)
