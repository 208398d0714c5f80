"""Physics core of the simulator: PyBullet only, never rclpy (thesis §5.1, Appendix A.2)."""

from .scenario import (
    ACTUATOR_NAME,
    ObjectSpec,
    Scenario,
    ScenarioError,
    load_scenario,
    parse_scenario,
    shipped_scenarios,
)
from .world import STATE_COLUMNS, CommandStatus, ContactPoint, PoseError, World, WorldSnapshot

__all__ = [
    "ACTUATOR_NAME", "CommandStatus", "ContactPoint", "ObjectSpec", "PoseError", "Scenario",
    "STATE_COLUMNS", "ScenarioError", "World", "WorldSnapshot", "load_scenario", "parse_scenario",
    "shipped_scenarios",
]
