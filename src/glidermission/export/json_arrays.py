"""numpy arrays as JSON lists and back, None kept: how every codec of the plan folder writes its arrays."""

from __future__ import annotations

import numpy as np


def as_list(values: np.ndarray | None) -> list | None:
    """An array as a JSON list (None stays None)."""
    return None if values is None else np.asarray(values).tolist()


def as_array(values: list | None, dtype=float) -> np.ndarray | None:
    """A JSON list as an array (None stays None)."""
    return None if values is None else np.asarray(values, dtype=dtype)
