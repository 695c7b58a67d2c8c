"""Stage 1: ocean data onto the metric grid."""

from .gridfile import read_grid, write_grid
from .gridmap import GridMap

__all__ = ["GridMap", "read_grid", "write_grid"]
