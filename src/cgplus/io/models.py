"""Pydantic models of the three interchange formats of formats.md.

``cgplus-scene/1`` (:class:`SceneDoc`), ``cgplus-goal/1`` (:class:`GoalDoc`)
and ``cgplus-plan/1`` (:class:`PlanDoc`). The models check everything that can
be checked on one field or one record (types, finite numbers, sizes > 0,
identifiers, unit quaternions, simple polygons, contain boxes, one of ``on`` /
``in`` / ``above``); what needs the whole document (unknown or duplicate ids,
parent cycles, surface names, mesh files) is checked by the loaders in
:mod:`cgplus.io.scene`, :mod:`cgplus.io.goal` and :mod:`cgplus.io.plan`.

Unknown fields are refused so that a typo (``"poes"``) is an error rather than
a silent default; the only free field is an optional ``description`` string at
the top level and on each object. :func:`validate` turns a pydantic
``ValidationError`` into the one-line :class:`~cgplus.errors.InputError` of
formats.md, with the field's JSON path (``$.objects[2].geometry[0].size``).
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError
from shapely.geometry import LinearRing, Polygon

from ..errors import InputError
from ..geometry import transforms as tf

SCENE_FORMAT = "cgplus-scene/1"
GOAL_FORMAT = "cgplus-goal/1"
PLAN_FORMAT = "cgplus-plan/1"
TRAJECTORY_FORMAT = "cgplus-trajectory/1"
ID_PATTERN = r"^[A-Za-z0-9_.-]+$"
ROOT_ID = "scene"

# -- field types ------------------------------------------------------------------

# Physical ranges: numbers outside them describe no scene a robot meets, and
# their squares and products overflow or underflow in the geometry.
MIN_LENGTH, MAX_LENGTH = 1e-4, 1e3
"""Sizes, radii and heights (m): from 0.1 mm to 1 km."""
MAX_COORDINATE = 1e4
"""Positions, surface heights, polygon and box corners, centres of mass (m): within 10 km of the origin."""
MIN_SCALE, MAX_SCALE = 1e-6, 1e6
"""Mesh scale factors (a mesh in micrometres to one in kilometres)."""
MIN_MASS, MAX_MASS = 1e-6, 1e6
"""Masses (kg): from a milligram to a thousand tonnes."""
MAX_ANGLE = 1e3
"""Roll, pitch and yaw (rad)."""
MAX_QUAT = 1e3
"""Quaternion components, before normalisation."""

Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
"""A finite number (an int is accepted; a bool or a string is not)."""

Positive = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
"""A finite number > 0."""

Length = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=MIN_LENGTH, le=MAX_LENGTH)]
"""A size, radius or height (m), in [:data:`MIN_LENGTH`, :data:`MAX_LENGTH`]."""

Coordinate = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
"""A position (m), within :data:`MAX_COORDINATE` of the origin."""

ScaleFactor = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=MIN_SCALE, le=MAX_SCALE)]
Mass = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=MIN_MASS, le=MAX_MASS)]
Angle = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]
QuatPart = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-MAX_QUAT, le=MAX_QUAT)]

Id = Annotated[str, Field(strict=True, pattern=ID_PATTERN)]
"""An object identifier, ``[A-Za-z0-9_.-]+``."""

Name = Annotated[str, Field(strict=True, min_length=1)]
"""A surface name (auto surfaces are called ``0:+z``, so any non-empty string)."""

Text = Annotated[str, Field(strict=True)]


def _vector(n: int, item: Any, what: str) -> Any:
    """A list of exactly ``n`` items; a wrong length gets one clear message."""

    def check_length(v: Any) -> Any:
        if not isinstance(v, (list, tuple)) or len(v) != n:
            raise PydanticCustomError("vector", f"must be a list of {n} {what}")
        return list(v)

    return Annotated[list[item], Field(min_length=n, max_length=n), BeforeValidator(check_length)]


Point2 = _vector(2, Coordinate, "numbers")
Point3 = _vector(3, Coordinate, "numbers")
Quat4 = _vector(4, QuatPart, "numbers")
Angles3 = _vector(3, Angle, "numbers")
Size3 = _vector(3, Length, "numbers > 0")
Scale3 = _vector(3, ScaleFactor, "numbers > 0")


class _Doc(BaseModel):
    """Base of every record: unknown fields are errors (typos are caught)."""

    model_config = ConfigDict(extra="forbid")


# -- poses ------------------------------------------------------------------------


class Pose(_Doc):
    """``{"xyz", "quat"}`` or ``{"xyz", "rpy"}`` (formats.md, Conventions).

    A missing ``xyz`` is zero and a missing rotation the identity. The
    quaternion is scalar-last and normalised here; a zero one is refused, as is
    giving both ``quat`` and ``rpy``.
    """

    model_config = ConfigDict(json_schema_extra={"not": {"required": ["quat", "rpy"]}})

    xyz: Point3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    quat: Quat4 | None = None
    rpy: Angles3 | None = None

    @field_validator("quat")
    @classmethod
    def _normalise(cls, q: list[float] | None) -> list[float] | None:
        if q is None:
            return q
        norm = math.sqrt(sum(x * x for x in q))
        if not norm > 1e-12:
            raise PydanticCustomError("quaternion", "quaternion must be non-zero")
        return [x / norm for x in q]

    @model_validator(mode="after")
    def _one_rotation(self) -> Pose:
        if self.quat is not None and self.rpy is not None:
            raise PydanticCustomError("pose", "give either quat or rpy, not both")
        return self

    def matrix(self) -> np.ndarray:
        """The pose as a ``(4, 4)`` float transform."""
        if self.rpy is not None:
            return tf.from_rpy(self.xyz, self.rpy)
        if self.quat is not None:
            return tf.from_quat(self.xyz, self.quat)
        return tf.translation(self.xyz)


def pose_matrix(pose: Pose | None) -> np.ndarray:
    """``(4, 4)`` transform of an optional pose (a missing pose is the identity)."""
    return np.eye(4) if pose is None else pose.matrix()


# -- primitives -------------------------------------------------------------------


class BoxDoc(_Doc):
    """A box of full extents ``size``, centred on its frame."""

    type: Literal["box"]
    size: Size3
    pose: Pose | None = None


class CylinderDoc(_Doc):
    """A cylinder along z, from ``-height/2`` to ``+height/2``."""

    type: Literal["cylinder"]
    radius: Length
    height: Length
    pose: Pose | None = None


class SphereDoc(_Doc):
    """A sphere."""

    type: Literal["sphere"]
    radius: Length
    pose: Pose | None = None


class ConeDoc(_Doc):
    """A cone along z, base at ``-height/2``, apex at ``+height/2``."""

    type: Literal["cone"]
    radius: Length
    height: Length
    pose: Pose | None = None


def _number_or_list(v: Any) -> str:
    return "<list>" if isinstance(v, (list, tuple)) else "<number>"


Scale = Annotated[
    Annotated[ScaleFactor, Tag("<number>")] | Annotated[Scale3, Tag("<list>")],
    Discriminator(_number_or_list),
]


class MeshDoc(_Doc):
    """A mesh file (``path`` relative to the scene file), optionally scaled."""

    type: Literal["mesh"]
    path: Name
    scale: Scale | None = None
    pose: Pose | None = None


PrimitiveDoc = Annotated[BoxDoc | CylinderDoc | SphereDoc | ConeDoc | MeshDoc, Field(discriminator="type")]


# -- surfaces ---------------------------------------------------------------------


class SupportDoc(_Doc):
    """A horizontal support region at height ``z`` of the object frame."""

    name: Name
    type: Literal["support"]
    z: Coordinate
    polygon: list[Point2] = Field(min_length=3)

    @field_validator("polygon")
    @classmethod
    def _simple(cls, pts: list[list[float]]) -> list[list[float]]:
        xy = np.asarray(pts, float)
        if np.linalg.matrix_rank(xy - xy[0], tol=1e-12) < 2:
            raise PydanticCustomError("polygon", "polygon has zero area (its points lie on one line)")
        ring = LinearRing(pts)
        if not ring.is_simple:
            raise PydanticCustomError("polygon", "polygon crosses itself")
        poly = Polygon(pts)
        if not poly.area > 1e-12:
            raise PydanticCustomError("polygon", "polygon has zero area")
        if not poly.is_valid:
            raise PydanticCustomError("polygon", "polygon is not valid")
        return pts


class BoxRange(_Doc):
    """The interior volume ``[min, max]`` of a contain surface."""

    min: Point3
    max: Point3

    @model_validator(mode="after")
    def _max_above_min(self) -> BoxRange:
        if not all(hi > lo for lo, hi in zip(self.min, self.max)):
            raise PydanticCustomError("box", "max must be above min on every axis")
        return self


class ContainDoc(_Doc):
    """An interior volume; children rest on its floor (``min`` z)."""

    name: Name
    type: Literal["contain"]
    box: BoxRange


SurfaceDoc = Annotated[SupportDoc | ContainDoc, Field(discriminator="type")]


def _auto_or_list(v: Any) -> str:
    return "<list>" if isinstance(v, (list, tuple)) else "<auto>"


def _check_surfaces(v: Any) -> Any:
    if v != "auto" and not isinstance(v, (list, tuple)):
        raise PydanticCustomError("surfaces", 'must be "auto" or a list of surfaces')
    return v


Surfaces = Annotated[
    Annotated[Literal["auto"], Tag("<auto>")] | Annotated[list[SurfaceDoc], Tag("<list>")],
    Discriminator(_auto_or_list),
    BeforeValidator(_check_surfaces),
]


# -- joints (motion.md, Articulated containers) -------------------------------------


class HandleDoc(_Doc):
    """A point ``{"xyz": [x, y, z]}`` in the object frame, closed configuration."""

    xyz: Point3


def _index_list_or_all(v: Any) -> str:
    return "<list>" if isinstance(v, (list, tuple)) else "<all>"


def _check_part(v: Any) -> Any:
    if v != "all" and not isinstance(v, (list, tuple)):
        raise PydanticCustomError("part", 'must be "all" or a list of geometry indices')
    return v


Part = Annotated[
    Annotated[Literal["all"], Tag("<all>")]
    | Annotated[list[Annotated[int, Field(strict=True)]], Field(min_length=1), Tag("<list>")],
    Discriminator(_index_list_or_all),
    BeforeValidator(_check_part),
]


class JointDoc(_Doc):
    """The joint of an articulated container: a door or lid (``revolute``) or a drawer (``prismatic``)."""

    type: Literal["revolute", "prismatic"]
    part: Part
    axis: Point3
    origin: Point3 | None = None
    opened: Angle  # radians (revolute) or metres (prismatic), bounded either way
    handle: HandleDoc | None = None

    @field_validator("axis")
    @classmethod
    def _unit(cls, v: list[float]) -> list[float]:
        norm = math.sqrt(sum(x * x for x in v))
        if not norm > 1e-9:
            raise PydanticCustomError("axis", "axis must be a non-zero vector")
        return v

    @field_validator("opened")
    @classmethod
    def _range(cls, v: float, info) -> float:
        if v == 0:
            raise PydanticCustomError("opened", "opened must be non-zero (the displacement from closed to opened)")
        if info.data.get("type") == "revolute" and abs(v) > math.pi + 1e-12:
            raise PydanticCustomError(
                "opened", "a revolute joint opens by at most pi radians, got {v}", {"v": _short(v)}
            )
        return v


# -- scene ------------------------------------------------------------------------


class ObjectDoc(_Doc):
    """One object of a scene (formats.md, Object fields)."""

    id: Id
    cls: Name | None = Field(None, alias="class")
    description: Text | None = None
    movable: Annotated[bool, Field(strict=True)] = True
    pose: Pose | None = None
    geometry: list[PrimitiveDoc] = Field(min_length=1)
    parent: Id | None = None
    surface: Name | None = None
    mass: Mass | None = None
    com: Point3 | None = None
    surfaces: Surfaces = "auto"
    status: Literal["opened", "closed"] | None = None
    joint: JointDoc | None = None

    @field_validator("id")
    @classmethod
    def _not_root(cls, v: str) -> str:
        if v == ROOT_ID:
            raise PydanticCustomError("id", '"scene" is the reserved id of the root')
        return v


# -- robot (motion.md, "The robot") ----------------------------------------------------


class GripperDoc(_Doc):
    """The gripper: widest graspable extent, reach of the fingertips past the tool origin."""

    max_width: Length
    depth: Length


class RobotDoc(_Doc):
    """A scene's robot: URDF, base stations, tool link, gripper and home configuration."""

    urdf: Name
    bases: list[Pose] = Field(min_length=1)
    tool_link: Name
    gripper: GripperDoc
    home: list[Number] = Field(min_length=1)


class SceneDoc(_Doc):
    """A ``cgplus-scene/1`` document."""

    format: Literal["cgplus-scene/1"]
    name: Text = ""
    description: Text | None = None
    swap: list[Id] | None = None
    objects: list[ObjectDoc]
    robot: RobotDoc | None = None


# -- goal -------------------------------------------------------------------------


class RelationDoc(_Doc):
    """One goal relation: exactly one of ``on``, ``in`` or its alias ``above``."""

    model_config = ConfigDict(
        json_schema_extra={"oneOf": [{"required": ["on"]}, {"required": ["in"]}, {"required": ["above"]}]}
    )

    object: Id
    on: Id | None = None
    in_: Id | None = Field(None, alias="in")
    above: Id | None = None

    @field_validator("object")
    @classmethod
    def _not_root(cls, v: str) -> str:
        if v == ROOT_ID:
            raise PydanticCustomError("id", '"scene" is the root, not an object that can move')
        return v

    @model_validator(mode="after")
    def _exactly_one(self) -> RelationDoc:
        given = [k for k, v in (("on", self.on), ("in", self.in_), ("above", self.above)) if v is not None]
        if len(given) != 1:
            raise PydanticCustomError(
                "relation", "give exactly one of on, in, above (got {given})", {"given": ", ".join(given) or "none"}
            )
        return self

    @property
    def kind(self) -> str:
        """``on`` or ``in`` (``above`` reads as ``in``)."""
        return "on" if self.on is not None else "in"

    @property
    def field(self) -> str:
        """The name of the field that was given: ``on``, ``in`` or ``above``."""
        return "on" if self.on is not None else ("in" if self.in_ is not None else "above")

    @property
    def target(self) -> str:
        return next(v for v in (self.on, self.in_, self.above) if v is not None)


class GoalDoc(_Doc):
    """A ``cgplus-goal/1`` document."""

    format: Literal["cgplus-goal/1"]
    description: Text | None = None
    relations: list[RelationDoc] = Field(default_factory=list)
    status: dict[Id, Literal["opened", "closed"]] = Field(default_factory=dict)


# -- plan -------------------------------------------------------------------------


class PickDoc(_Doc):
    """Lift ``object`` (with its descendants) off its parent ``from``."""

    type: Literal["pick"]
    object: Id
    from_: Id = Field(alias="from")


class PlaceDoc(_Doc):
    """Put the held ``object`` at world ``pose`` on surface ``surface`` of ``on``."""

    type: Literal["place"]
    object: Id
    on: Id
    surface: Name
    pose: Pose


class OpenDoc(_Doc):
    """Open container ``object``."""

    type: Literal["open"]
    object: Id


class CloseDoc(_Doc):
    """Close container ``object``."""

    type: Literal["close"]
    object: Id


ActionDoc = Annotated[PickDoc | PlaceDoc | OpenDoc | CloseDoc, Field(discriminator="type")]


class PlanDoc(_Doc):
    """A ``cgplus-plan/1`` document. Only a solved plan has actions."""

    format: Literal["cgplus-plan/1"]
    description: Text | None = None
    status: Literal["solved", "infeasible", "timeout"]
    reason: Text | None = None
    seed: Annotated[int, Field(strict=True)] | None = None
    actions: list[ActionDoc] = Field(default_factory=list)
    goal_scene: SceneDoc | None = None
    timings: dict[str, Number] = Field(default_factory=dict)
    stats: dict[str, Any] = Field(default_factory=dict)

    @field_validator("actions")
    @classmethod
    def _only_solved_acts(cls, actions: list, info) -> list:
        status = info.data.get("status")
        if actions and status is not None and status != "solved":
            raise PydanticCustomError(
                "plan", "a plan with status '{status}' has no actions (only a solved plan has)", {"status": status}
            )
        return actions


# -- trajectory (motion.md, "Trajectory file") ----------------------------------------

SEGMENT_KINDS = ("transit", "approach", "retreat", "transfer", "open", "close")


class HoldingDoc(_Doc):
    """The held object and its pose in the tool frame."""

    object: Id
    grasp: Pose


class SegmentDoc(_Doc):
    """One segment: the action it serves, its kind, base station, grip and joint path."""

    action: Annotated[int, Field(strict=True, ge=0)]
    kind: Literal["transit", "approach", "retreat", "transfer", "open", "close"]
    base: Annotated[int, Field(strict=True, ge=0)] = 0
    holding: HoldingDoc | None = None
    gripper: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)] | None = None
    path: list[list[Number]] = Field(min_length=1)
    time: list[Number] | None = None


class TrajectoryDoc(_Doc):
    """A ``cgplus-trajectory/1`` document."""

    format: Literal["cgplus-trajectory/1"]
    description: Text | None = None
    status: Literal["solved", "unreachable", "timeout"]
    reason: Text | None = None
    joints: list[Name] = Field(min_length=1)
    segments: list[SegmentDoc] = Field(default_factory=list)
    timings: dict[str, Number] = Field(default_factory=dict)


# -- errors -----------------------------------------------------------------------

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def json_path(loc: tuple, doc: Any = None, prefix: str = "$") -> str:
    """The JSON path of a pydantic error location, walking the input ``doc``.

    Pydantic puts union tags (``box``, ``list``, ``function-after[...]``) into
    ``loc``; they are dropped by following ``doc``: a string step is kept when
    it is a key of the current object, or when it is the last step and looks
    like a field name (a missing field).
    """
    out = prefix
    node = doc
    for i, step in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(step, int) and isinstance(node, (list, tuple)):
            out += f"[{step}]"
            node = node[step] if 0 <= step < len(node) else None
        elif isinstance(node, dict) and step in node:
            out += f".{step}" if _KEY.match(str(step)) else f"[{str(step)!r}]"
            node = node[step]
        elif isinstance(node, dict) and last and isinstance(step, str) and _KEY.match(step):
            out += f".{step}"
            node = None
        # anything else is a union tag or a dict-key marker: not part of the path
    return out


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _describe(err: dict) -> tuple[str, bool]:
    """A short message for one pydantic error, and whether to point at ``.type``."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    got = err.get("input")
    scalar = isinstance(got, (int, float, str, bool)) or got is None
    tail = f", got {_short(got)}" if scalar else ""
    if kind == "missing":
        return "required field is missing", False
    if kind == "extra_forbidden":
        return "unknown field (see formats.md for the fields allowed here)", False
    if kind in ("float_type", "float_parsing"):
        return f"must be a number{tail}", False
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return f"must be an integer{tail}", False
    if kind == "finite_number":
        return f"must be a finite number (NaN and infinity are not allowed){tail}", False
    if kind == "greater_than":
        return f"must be > {ctx.get('gt', 0):g}{tail}", False
    if kind == "greater_than_equal":
        lo = ctx.get("ge", 0)
        if lo > 0 and isinstance(got, (int, float)) and got <= 0:
            return f"must be > 0{tail}", False  # formats.md: sizes, scales and masses are > 0
        return f"must be at least {lo:g}{tail}", False
    if kind == "less_than_equal":
        return f"must be at most {ctx.get('le', 0):g}{tail}", False
    if kind in ("string_type", "string_sub_type"):
        return f"must be a string{tail}", False
    if kind == "string_pattern_mismatch":
        return f"must be an identifier matching [A-Za-z0-9_.-]+{tail}", False
    if kind == "string_too_short":
        return "must not be empty", False
    if kind == "bool_type":
        return f"must be true or false{tail}", False
    if kind == "list_type":
        return f"must be a list{tail}", False
    if kind == "too_short":
        n = ctx.get("min_length")
        return f"must have at least {n} item{'' if n == 1 else 's'}, got {ctx.get('actual_length')}", False
    if kind == "too_long":
        return f"must have at most {ctx.get('max_length')} items, got {ctx.get('actual_length')}", False
    if kind in ("dict_type", "model_type", "model_attributes_type"):
        return f"must be an object{tail}", False
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}{tail}", False
    if kind == "union_tag_not_found":
        return f"missing field {ctx.get('discriminator', 'type')}", True
    if kind == "union_tag_invalid":
        return f"unknown type {ctx.get('tag')!r}, expected one of {ctx.get('expected_tags')}", True
    msg = err.get("msg", "is not valid")
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    return msg, False


def input_error(exc: ValidationError, doc: Any, file: str | None = None, prefix: str = "$") -> InputError:
    """The :class:`InputError` for the most specific (deepest) error of ``exc``."""
    errors = exc.errors(include_url=False)
    best = max(range(len(errors)), key=lambda i: (len(json_path(errors[i]["loc"], doc, prefix)), -i))
    err = errors[best]
    message, at_type = _describe(err)
    path = json_path(err["loc"], doc, prefix)
    if at_type:
        path += ".type"
    message = " ".join(str(message).split())  # one line, whatever the input held
    return InputError(message, path=path, file=file)


def validate(model: type[BaseModel], doc: Any, file: str | None = None, prefix: str = "$") -> Any:
    """Validate ``doc`` against ``model``; raise a one-line :class:`InputError` if it breaks it."""
    if not isinstance(doc, dict):
        raise InputError(f"must be a JSON object, got {type(doc).__name__}", path=prefix, file=file)
    try:
        return model.model_validate(doc)
    except ValidationError as exc:
        raise input_error(exc, doc, file, prefix) from None
