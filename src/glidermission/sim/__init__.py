"""Stage 4c: the simulated surfacing loop: fly the commands through the currents and record what happened."""
