"""Stage 3: from a cell path to surfacing waypoints, safe dive depths, commands and the sawtooth."""

from .flown import flown_mission
from .mission import GlideSettings, Mission, Trajectory, Waypoints, plan_mission

__all__ = ["GlideSettings", "Mission", "Trajectory", "Waypoints", "flown_mission", "plan_mission"]
