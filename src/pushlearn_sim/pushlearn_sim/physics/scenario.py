"""Scenario files: the objects of a simulated world, loaded and validated from YAML.

A scenario describes the world of thesis §5.1 (Table 5.1): a spherical actuator and box
objects with name, id, shape, size, mass, friction coefficient and start pose on the table.
Sizes follow Table 5.1: one value is a sphere's radius, three values are a box's width,
depth and height (full extents, metres). Every scenario holds exactly one sphere named
``actuator``.

Example::

    ground: {friction: 1.0}
    objects:
      - {name: actuator, id: 0, shape: sphere, size: [0.025], mass: 10.0, friction: 0.01,
         start: {x: 0.0, y: 0.0}}
      - {name: blue, id: 1, shape: box, size: [0.5, 0.1, 0.1], mass: 1.0, friction: 0.9,
         spinning_friction: 0.045, start: {x: 0.0, y: 0.25, yaw: 0.0}}

Every number must lie within the plausibility bounds of the graph
(``pushlearn_common.plausibility``: start poses within the workspace, sizes, masses,
friction and gravity within physical ranges, ids within uint32), and no two objects may
overlap at their start poses. Errors name the file, the field, the bound and the value, e.g.
``thesis.yaml: objects[1].size[0] must be in [0.001, 10] m, got -0.5``.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import yaml
from pushlearn_common.plausibility import (
    COLOR,
    FRICTION,
    GRAVITY,
    MASS,
    OBJECT_ID,
    SIZE,
    STATIC_MASS,
    WORKSPACE_XY,
    YAW,
    Footprint,
    PlausibilityError,
    Range,
    check_integer,
    check_number,
    footprint_overlap,
    footprints_overlap,
)

ACTUATOR_NAME = "actuator"
SHAPES = ("sphere", "box")
SIZE_LENGTHS = {"sphere": 1, "box": 3}
DEFAULT_COLOR = (0.6, 0.6, 0.6, 1.0)

_TOP_KEYS = {"name", "description", "gravity", "ground", "objects"}
_GROUND_KEYS = {"friction"}
_OBJECT_REQUIRED = ("name", "id", "shape", "size", "mass", "friction", "start")
_OBJECT_OPTIONAL = ("spinning_friction", "static", "color")
_START_REQUIRED = ("x", "y")
_START_OPTIONAL = ("yaw",)


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class ObjectSpec:
    """One object of the scenario (Table 5.1), SI units; ``start_yaw`` in rad."""

    name: str
    id: int
    shape: str
    size: tuple[float, ...]
    mass: float
    friction: float
    spinning_friction: float
    start_x: float
    start_y: float
    start_yaw: float
    is_static: bool
    color: tuple[float, float, float, float]

    @property
    def half_height(self) -> float:
        """Height of the centre above the table when the object rests on it."""
        return self.size[0] if self.shape == "sphere" else 0.5 * self.size[2]

    @property
    def scale(self) -> tuple[float, float, float]:
        """Extents as ModelState.scale: sphere -> radius in x (and y, z); box -> full extents."""
        if self.shape == "sphere":
            return (self.size[0],) * 3
        return tuple(self.size)


@dataclass(frozen=True)
class Scenario:
    """A validated world: objects in file order, the actuator among them."""

    name: str
    source: str
    gravity: float
    ground_friction: float
    objects: tuple[ObjectSpec, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(spec.name for spec in self.objects)

    @property
    def actuator_index(self) -> int:
        return self.names.index(ACTUATOR_NAME)


class _Checker:
    """Field checks that raise ScenarioError naming the file and the field path."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, field: str, problem: str):
        raise ScenarioError(f"{self.source}: {field} {problem}")

    def mapping(self, value, field: str, required, optional) -> dict:
        if not isinstance(value, dict):
            self.fail(field or "the top level",
                      f"must be a mapping, got {type(value).__name__}")
        prefix = f"{field}." if field else ""
        for key in required:
            if key not in value:
                self.fail(f"{prefix}{key}", "is missing")
        unknown = sorted(set(value) - set(required) - set(optional), key=str)
        if unknown:
            self.fail(f"{prefix}{unknown[0]}", f"is not a known field "
                      f"(known: {', '.join(sorted(set(required) | set(optional)))})")
        return value

    def number(self, value, field: str, bound: Range) -> float:
        try:
            return check_number(value, field, bound)
        except PlausibilityError as err:  # names the field, the bound and the value
            raise ScenarioError(f"{self.source}: {err}") from None

    def integer(self, value, field: str, bound: Range) -> int:
        try:
            return check_integer(value, field, bound)
        except PlausibilityError as err:  # names the field, the bound and the value
            raise ScenarioError(f"{self.source}: {err}") from None

    def text(self, value, field: str) -> str:
        if not isinstance(value, str) or not value.strip():
            self.fail(field, f"must be a non-empty string, got {value!r}")
        return value

    def boolean(self, value, field: str) -> bool:
        if not isinstance(value, bool):
            self.fail(field, f"must be true or false, got {value!r}")
        return value

    def sequence(self, value, field: str, length: int) -> list:
        if not isinstance(value, list) or len(value) != length:
            self.fail(field, f"must be a list of {length} numbers, got {value!r}")
        return value


def _parse_object(check: _Checker, raw, field: str) -> ObjectSpec:
    obj = check.mapping(raw, field, _OBJECT_REQUIRED, _OBJECT_OPTIONAL)
    name = check.text(obj["name"], f"{field}.name")
    shape = obj["shape"]
    if shape not in SHAPES:
        check.fail(f"{field}.shape", f"must be one of {', '.join(SHAPES)}, got {shape!r}")
    size_raw = check.sequence(obj["size"], f"{field}.size", SIZE_LENGTHS[shape])
    size = tuple(check.number(v, f"{field}.size[{i}]", SIZE) for i, v in enumerate(size_raw))
    is_static = check.boolean(obj.get("static", False), f"{field}.static")
    mass = check.number(obj["mass"], f"{field}.mass", STATIC_MASS if is_static else MASS)
    start = check.mapping(obj["start"], f"{field}.start", _START_REQUIRED, _START_OPTIONAL)
    color_raw = check.sequence(obj.get("color", list(DEFAULT_COLOR)), f"{field}.color", 4)
    color = tuple(check.number(v, f"{field}.color[{i}]", COLOR)
                  for i, v in enumerate(color_raw))
    return ObjectSpec(
        name=name,
        id=check.integer(obj["id"], f"{field}.id", OBJECT_ID),
        shape=shape,
        size=size,
        mass=mass,
        friction=check.number(obj["friction"], f"{field}.friction", FRICTION),
        spinning_friction=check.number(obj.get("spinning_friction", 0.0),
                                       f"{field}.spinning_friction", FRICTION),
        start_x=check.number(start["x"], f"{field}.start.x", WORKSPACE_XY),
        start_y=check.number(start["y"], f"{field}.start.y", WORKSPACE_XY),
        start_yaw=check.number(start.get("yaw", 0.0), f"{field}.start.yaw", YAW),
        is_static=is_static,
        color=color,
    )


def footprint(spec: ObjectSpec) -> Footprint:
    """Where an object covers the table at its start pose."""
    if spec.shape == "sphere":
        return Footprint(spec.start_x, spec.start_y, radius=spec.size[0])
    return Footprint(spec.start_x, spec.start_y, spec.start_yaw,
                     half_x=0.5 * spec.size[0], half_y=0.5 * spec.size[1])


def _refuse_overlaps(check: _Checker, objects: tuple[ObjectSpec, ...]):
    footprints = [footprint(spec) for spec in objects]
    for i, a in enumerate(footprints):
        for j in range(i):
            if footprints_overlap(a, footprints[j]):
                check.fail(f"objects[{i}].start", (
                    f"puts {objects[i].name!r} {footprint_overlap(a, footprints[j]):.4g} m "
                    f"into {objects[j].name!r} (objects[{j}]); objects must not overlap at "
                    "their start poses"))


def parse_scenario(data, source: str) -> Scenario:
    """Validate already-parsed YAML ``data``; ``source`` names it in error messages."""
    check = _Checker(source)
    top = check.mapping(data, "", ("objects",), _TOP_KEYS - {"objects"})
    ground = check.mapping(top.get("ground", {}), "ground", (), _GROUND_KEYS)
    raw_objects = top["objects"]
    if not isinstance(raw_objects, list) or not raw_objects:
        check.fail("objects", "must be a non-empty list")
    objects = tuple(_parse_object(check, raw, f"objects[{i}]")
                    for i, raw in enumerate(raw_objects))
    for key in ("name", "id"):
        seen = {}
        for i, spec in enumerate(objects):
            value = getattr(spec, key)
            if value in seen:
                check.fail(f"objects[{i}].{key}", f"{value!r} repeats objects[{seen[value]}]")
            seen[value] = i
    actuators = [i for i, spec in enumerate(objects) if spec.name == ACTUATOR_NAME]
    if not actuators:
        check.fail("objects", f"must contain an object named {ACTUATOR_NAME!r}")
    actuator = objects[actuators[0]]
    if actuator.shape != "sphere" or actuator.is_static:
        check.fail(f"objects[{actuators[0]}]", "(the actuator) must be a non-static sphere")
    _refuse_overlaps(check, objects)
    return Scenario(
        name=str(top.get("name", Path(source).stem)),
        source=source,
        gravity=check.number(top.get("gravity", -9.81), "gravity", GRAVITY),
        ground_friction=check.number(ground.get("friction", 1.0), "ground.friction", FRICTION),
        objects=objects,
    )


def shipped_scenarios() -> tuple[str, ...]:
    """Names of the scenario files shipped in pushlearn_sim/scenarios."""
    folder = resources.files("pushlearn_sim") / "scenarios"
    return tuple(sorted(p.name.removesuffix(".yaml") for p in folder.iterdir()
                        if p.name.endswith(".yaml")))


def resolve_scenario_path(name_or_path: str) -> Path:
    """A scenario file path, or the name of a shipped scenario (``thesis``, ``thesis.yaml``)."""
    path = Path(name_or_path).expanduser()
    if path.is_file():
        return path
    shipped = resources.files("pushlearn_sim") / "scenarios" / (
        name_or_path if name_or_path.endswith(".yaml") else f"{name_or_path}.yaml")
    if "/" not in name_or_path and shipped.is_file():
        return Path(str(shipped))
    raise ScenarioError(f"{name_or_path}: no such scenario file "
                        f"(shipped scenarios: {', '.join(shipped_scenarios())})")


def load_scenario(name_or_path: str) -> Scenario:
    """Load and validate a scenario file or shipped scenario; raises ScenarioError."""
    path = resolve_scenario_path(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"{path.name}: cannot be read ({err})") from err
    except yaml.YAMLError as err:
        raise ScenarioError(f"{path.name}: is not valid YAML ({err})") from err
    return parse_scenario(data, path.name)
