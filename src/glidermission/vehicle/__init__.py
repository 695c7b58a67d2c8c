"""The simulated vehicle this project ships: a glider on MAVLink that takes missions and flies them."""
