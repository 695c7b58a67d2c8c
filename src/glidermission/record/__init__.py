"""Stage 4d: review recordings (MCAP for Foxglove, Rerun .rrd)."""
