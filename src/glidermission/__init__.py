"""Time-optimal mission planning for a hybrid AUV in glider mode."""

__version__ = "0.1.0"

try:
    from .kernel_cache import use_kernel_cache

    use_kernel_cache()
except KeyboardInterrupt:  # Ctrl-C as `python -m glidermission` starts: one line and 130, as anywhere else
    import sys

    sys.stderr.write("interrupted; nothing was written\n")
    raise SystemExit(130) from None
