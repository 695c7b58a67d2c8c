"""Time-optimal mission planning for a hybrid AUV in glider mode."""

from .kernel_cache import use_kernel_cache

__version__ = "0.1.0"

use_kernel_cache()
