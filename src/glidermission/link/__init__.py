"""Stage 4b: MAVLink: mission upload/download with verification and signing, and a simulated glider."""
