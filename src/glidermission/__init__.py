"""Time-optimal mission planning for a hybrid AUV in glider mode."""

__version__ = "0.1.0"
