"""Typed records of the interchange formats of formats.md and motion.md.

``cgplus-scene/1`` (:class:`SceneDoc`), ``cgplus-goal/1`` (:class:`GoalDoc`),
``cgplus-plan/1`` (:class:`PlanDoc`) and ``cgplus-trajectory/1``
(:class:`TrajectoryDoc`), as :mod:`msgspec` structs. The records check
everything that can be checked on one field or one record (types, finite
numbers, physical ranges, identifiers, unit quaternions, simple polygons,
contain boxes, one of ``on`` / ``in`` / ``above``); what needs the whole
document (unknown or duplicate ids, parent cycles, surface names, mesh files)
is checked by the loaders in :mod:`cgplus.io.scene`, :mod:`cgplus.io.goal` and
:mod:`cgplus.io.plan`.

msgspec rather than pydantic: every command validates its inputs, and
pydantic's import and model construction cost ~0.15 s of each process, half of
what ``cgplus plan`` of ten plates may take; msgspec imports in
~0.02 s and validates a 10,000-object scene in milliseconds.

Unknown fields are refused so that a typo (``"poes"``) is an error rather than
a silent default; the only free field is an optional ``description`` string at
the top level and on each object. When msgspec refuses a document,
:func:`validate` walks it beside the record types to find the first value that
breaks them and raises the one-line :class:`~cgplus.errors.InputError` of the
formats, with the field's JSON path (``$.objects[2].geometry[0].size``).
"""

from __future__ import annotations

import math
import operator
import re
import sys
import types
import typing
from typing import Annotated, Any, ClassVar, Literal

import msgspec
import numpy as np
from msgspec import Meta, Struct, field

from ..errors import InputError
from ..geometry import transforms as tf
from ..geometry.regions import is_convex_ring

SCENE_FORMAT = "cgplus-scene/1"
GOAL_FORMAT = "cgplus-goal/1"
PLAN_FORMAT = "cgplus-plan/1"
TRAJECTORY_FORMAT = "cgplus-trajectory/1"
ID_PATTERN = r"^[A-Za-z0-9_.-]+$(?!\n)"
"""Identifiers: ``[A-Za-z0-9_.-]+`` (the look-ahead keeps Python's ``$`` from accepting a final newline)."""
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
_MAX_FLOAT = sys.float_info.max
"""Bounds of an otherwise unbounded number: NaN and infinity fall outside them."""

Number = Annotated[float, Meta(ge=-_MAX_FLOAT, le=_MAX_FLOAT)]
"""A finite number (an int is accepted; a bool or a string is not)."""

Positive = Annotated[float, Meta(gt=0, le=_MAX_FLOAT)]
"""A finite number > 0."""

Length = Annotated[float, Meta(ge=MIN_LENGTH, le=MAX_LENGTH)]
"""A size, radius or height (m), in [:data:`MIN_LENGTH`, :data:`MAX_LENGTH`]."""

Coordinate = Annotated[float, Meta(ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
"""A position (m), within :data:`MAX_COORDINATE` of the origin."""

ScaleFactor = Annotated[float, Meta(ge=MIN_SCALE, le=MAX_SCALE)]
Mass = Annotated[float, Meta(ge=MIN_MASS, le=MAX_MASS)]
Angle = Annotated[float, Meta(ge=-MAX_ANGLE, le=MAX_ANGLE)]
QuatPart = Annotated[float, Meta(ge=-MAX_QUAT, le=MAX_QUAT)]
Index = Annotated[int, Meta(ge=0)]

Id = Annotated[str, Meta(pattern=ID_PATTERN)]
"""An object identifier, ``[A-Za-z0-9_.-]+``."""

Name = Annotated[str, Meta(min_length=1)]
"""A surface name (auto surfaces are called ``0:+z``, so any non-empty string)."""

Text = str


def _vector(n: int, item: Any, what: str) -> Any:
    """A list of exactly ``n`` items; a wrong length or type gets one clear message."""
    return Annotated[list[item], Meta(min_length=n, max_length=n, extra={"message": f"must be a list of {n} {what}"})]


def _said(message: str, annotation: Any) -> Any:
    """``annotation`` with the message a wrong type or value gets (instead of the generic one)."""
    return Annotated[annotation, Meta(extra={"message": message})]


Point2 = _vector(2, Coordinate, "numbers")
Point3 = _vector(3, Coordinate, "numbers")
Quat4 = _vector(4, QuatPart, "numbers")
Angles3 = _vector(3, Angle, "numbers")
Size3 = _vector(3, Length, "numbers > 0")
Scale3 = _vector(3, ScaleFactor, "numbers > 0")


class FieldError(ValueError):
    """A record check that failed on one of its fields: ``@field: message`` (the path points at the field)."""

    def __init__(self, name: str, message: str):
        super().__init__(f"@{name}: {message}")


class _Doc(Struct, forbid_unknown_fields=True, kw_only=True):
    """Base of every record: unknown fields are errors (typos are caught)."""

    schema_extra: ClassVar[dict | None] = None
    """JSON Schema keywords of the whole record that its fields cannot say (see :mod:`cgplus.io.schema`)."""


def _zero3() -> list[float]:
    return [0.0, 0.0, 0.0]


# -- poses ------------------------------------------------------------------------


class Pose(_Doc, kw_only=True):
    """``{"xyz", "quat"}`` or ``{"xyz", "rpy"}`` (formats.md, Conventions).

    A missing ``xyz`` is zero and a missing rotation the identity. The
    quaternion is scalar-last and normalised here; a zero one is refused, as is
    giving both ``quat`` and ``rpy``.
    """

    schema_extra: ClassVar[dict] = {"not": {"required": ["quat", "rpy"]}}

    xyz: Point3 = field(default_factory=_zero3)
    quat: Quat4 | None = None
    rpy: Angles3 | None = None

    def __post_init__(self) -> None:
        if self.quat is not None:
            norm = math.sqrt(sum(x * x for x in self.quat))
            if not norm > 1e-12:
                raise FieldError("quat", "quaternion must be non-zero")
            self.quat = [x / norm for x in self.quat]
            if self.rpy is not None:
                raise ValueError("give either quat or rpy, not both")

    def matrix(self) -> np.ndarray:
        """The pose as a ``(4, 4)`` float transform."""
        if self.rpy is not None:
            return tf.from_rpy(self.xyz, self.rpy)
        if self.quat is not None:
            return tf.from_quat(self.xyz, self.quat)
        return tf.translation(self.xyz)


def pose_matrix(pose: Pose | None) -> np.ndarray:
    """``(4, 4)`` transform of an optional pose (a missing pose is the identity)."""
    return tf.IDENTITY.copy() if pose is None else pose.matrix()


DIGITS = 9
"""Poses and numbers derived from matrices are written rounded to 1e-9."""


def rounded(x: float) -> float:
    """``x`` as written to a file: rounded to :data:`DIGITS` decimals, never ``-0.0``."""
    return round(float(x), DIGITS) + 0.0  # + 0.0 turns -0.0 into 0.0


def pose_doc(T: np.ndarray) -> dict:
    """``{"xyz", "quat"}`` of a ``(4, 4)`` transform, rounded to 1e-9 (the inverse of :func:`pose_matrix`)."""
    return {"xyz": [rounded(v) for v in T[:3, 3]], "quat": [rounded(v) for v in tf.to_quat(T)]}


# -- primitives -------------------------------------------------------------------


class BoxDoc(_Doc, kw_only=True, tag_field="type", tag="box"):
    """A box of full extents ``size``, centred on its frame."""

    type: ClassVar[str] = "box"
    size: Size3
    pose: Pose | None = None


class CylinderDoc(_Doc, kw_only=True, tag_field="type", tag="cylinder"):
    """A cylinder along z, from ``-height/2`` to ``+height/2``."""

    type: ClassVar[str] = "cylinder"
    radius: Length
    height: Length
    pose: Pose | None = None


class SphereDoc(_Doc, kw_only=True, tag_field="type", tag="sphere"):
    """A sphere."""

    type: ClassVar[str] = "sphere"
    radius: Length
    pose: Pose | None = None


class ConeDoc(_Doc, kw_only=True, tag_field="type", tag="cone"):
    """A cone along z, base at ``-height/2``, apex at ``+height/2``."""

    type: ClassVar[str] = "cone"
    radius: Length
    height: Length
    pose: Pose | None = None


Scale = _said("must be a number > 0 or a list of 3 numbers > 0", ScaleFactor | Scale3)


class MeshDoc(_Doc, kw_only=True, tag_field="type", tag="mesh"):
    """A mesh file (``path`` relative to the scene file), optionally scaled."""

    type: ClassVar[str] = "mesh"
    path: Name
    scale: Scale | None = None
    pose: Pose | None = None


PrimitiveDoc = BoxDoc | CylinderDoc | SphereDoc | ConeDoc | MeshDoc


# -- surfaces ---------------------------------------------------------------------


class SupportDoc(_Doc, kw_only=True, tag_field="type", tag="support"):
    """A horizontal support region at height ``z`` of the object frame."""

    type: ClassVar[str] = "support"
    name: Name
    z: Coordinate
    polygon: Annotated[list[Point2], Meta(min_length=3)]

    def __post_init__(self) -> None:
        pts = self.polygon
        if is_convex_ring(pts):  # the common case, proven without shapely
            return
        from shapely.geometry import LinearRing, Polygon

        xy = np.asarray(pts, float)
        if np.linalg.matrix_rank(xy - xy[0], tol=1e-12) < 2:
            raise FieldError("polygon", "polygon has zero area (its points lie on one line)")
        if not LinearRing(pts).is_simple:
            raise FieldError("polygon", "polygon crosses itself")
        poly = Polygon(pts)
        if not poly.area > 1e-12:
            raise FieldError("polygon", "polygon has zero area")
        if not poly.is_valid:
            raise FieldError("polygon", "polygon is not valid")


class BoxRange(_Doc, kw_only=True):
    """The interior volume ``[min, max]`` of a contain surface."""

    min: Point3
    max: Point3

    def __post_init__(self) -> None:
        if not all(hi > lo for lo, hi in zip(self.min, self.max)):
            raise ValueError("max must be above min on every axis")


class ContainDoc(_Doc, kw_only=True, tag_field="type", tag="contain"):
    """An interior volume; children rest on its floor (``min`` z)."""

    type: ClassVar[str] = "contain"
    name: Name
    box: BoxRange


SurfaceDoc = SupportDoc | ContainDoc

Surfaces = _said('must be "auto" or a list of surfaces', Literal["auto"] | list[SurfaceDoc])


# -- joints (motion.md, Articulated containers) -------------------------------------


class HandleDoc(_Doc, kw_only=True):
    """A point ``{"xyz": [x, y, z]}`` in the object frame, closed configuration."""

    xyz: Point3


Part = _said(
    'must be "all" or a list of geometry indices',
    Literal["all"] | Annotated[list[int], Meta(min_length=1)],
)


class JointDoc(_Doc, kw_only=True):
    """The joint of an articulated container: a door or lid (``revolute``) or a drawer (``prismatic``)."""

    type: Literal["revolute", "prismatic"]
    part: Part
    axis: Point3
    origin: Point3 | None = None
    opened: Angle  # radians (revolute) or metres (prismatic), bounded either way
    handle: HandleDoc | None = None

    def __post_init__(self) -> None:
        if not math.sqrt(sum(x * x for x in self.axis)) > 1e-9:
            raise FieldError("axis", "axis must be a non-zero vector")
        if self.opened == 0:
            raise FieldError("opened", "opened must be non-zero (the displacement from closed to opened)")
        if self.type == "revolute" and abs(self.opened) > math.pi + 1e-12:
            raise FieldError("opened", f"a revolute joint opens by at most pi radians, got {_short(self.opened)}")


# -- scene ------------------------------------------------------------------------

Status = Literal["opened", "closed"]


class ObjectDoc(_Doc, kw_only=True, rename={"cls": "class"}):
    """One object of a scene (formats.md, Object fields)."""

    id: Id
    cls: Name | None = None
    description: Text | None = None
    movable: bool = True
    pose: Pose | None = None
    geometry: Annotated[list[PrimitiveDoc], Meta(min_length=1)]
    parent: Id | None = None
    surface: Name | None = None
    mass: Mass | None = None
    com: Point3 | None = None
    surfaces: Surfaces = "auto"
    status: Status | None = None
    joint: JointDoc | None = None

    def __post_init__(self) -> None:
        if self.id == ROOT_ID:
            raise FieldError("id", '"scene" is the reserved id of the root')


# -- robot (motion.md, "The robot") ----------------------------------------------------


class GripperDoc(_Doc, kw_only=True):
    """The gripper: widest graspable extent, reach of the fingertips past the tool origin.

    Optional: ``clearance``, how much wider than the object the fingers open
    before closing (m, default 0.01); ``joints``, the URDF's finger joints
    (default: every movable joint below the tool link).
    """

    max_width: Length
    depth: Length
    clearance: Annotated[float, Meta(ge=0.0, le=0.1)] | None = None
    joints: Annotated[list[Name], Meta(min_length=1)] | None = None


class RobotDoc(_Doc, kw_only=True):
    """A scene's robot: URDF, base stations, tool link, gripper and home configuration."""

    urdf: Name
    bases: Annotated[list[Pose], Meta(min_length=1)]
    tool_link: Name
    gripper: GripperDoc
    home: Annotated[list[Number], Meta(min_length=1)]


class SceneDoc(_Doc, kw_only=True):
    """A ``cgplus-scene/1`` document."""

    format: Literal["cgplus-scene/1"]
    name: Text = ""
    description: Text | None = None
    swap: list[Id] | None = None
    objects: list[ObjectDoc]
    robot: RobotDoc | None = None


# -- goal -------------------------------------------------------------------------


class RelationDoc(_Doc, kw_only=True, rename={"in_": "in"}):
    """One goal relation: exactly one of ``on``, ``in`` or its alias ``above``."""

    schema_extra: ClassVar[dict] = {"oneOf": [{"required": ["on"]}, {"required": ["in"]}, {"required": ["above"]}]}

    object: Id
    on: Id | None = None
    in_: Id | None = None
    above: Id | None = None

    def __post_init__(self) -> None:
        if self.object == ROOT_ID:
            raise FieldError("object", '"scene" is the root, not an object that can move')
        given = [k for k, v in (("on", self.on), ("in", self.in_), ("above", self.above)) if v is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of on, in, above (got {', '.join(given) or 'none'})")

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


class GoalDoc(_Doc, kw_only=True):
    """A ``cgplus-goal/1`` document."""

    format: Literal["cgplus-goal/1"]
    description: Text | None = None
    relations: list[RelationDoc] = field(default_factory=list)
    status: dict[Id, Status] = field(default_factory=dict)


# -- plan -------------------------------------------------------------------------


class PickDoc(_Doc, kw_only=True, tag_field="type", tag="pick", rename={"from_": "from"}):
    """Lift ``object`` (with its descendants) off its parent ``from``."""

    type: ClassVar[str] = "pick"
    object: Id
    from_: Id


class PlaceDoc(_Doc, kw_only=True, tag_field="type", tag="place"):
    """Put the held ``object`` at world ``pose`` on surface ``surface`` of ``on``."""

    type: ClassVar[str] = "place"
    object: Id
    on: Id
    surface: Name
    pose: Pose


class OpenDoc(_Doc, kw_only=True, tag_field="type", tag="open"):
    """Open container ``object``."""

    type: ClassVar[str] = "open"
    object: Id


class CloseDoc(_Doc, kw_only=True, tag_field="type", tag="close"):
    """Close container ``object``."""

    type: ClassVar[str] = "close"
    object: Id


ActionDoc = PickDoc | PlaceDoc | OpenDoc | CloseDoc


class ExecutionDoc(_Doc, kw_only=True):
    """How the arm carried the plan out (``plan --execute``): the trajectory's status, why it failed, its file."""

    status: Literal["solved", "unreachable", "timeout"]
    reason: Text | None = None
    trajectory: Text | None = None


class PlanDoc(_Doc, kw_only=True):
    """A ``cgplus-plan/1`` document. Only a solved plan has actions."""

    format: Literal["cgplus-plan/1"]
    description: Text | None = None
    status: Literal["solved", "infeasible", "timeout"]
    outcome: Literal["solved", "infeasible", "timeout", "gave-up", "error"] | None = None
    """Optional: the planner's own word, ``gave-up`` or ``error`` where ``status`` says ``timeout``."""
    reason: Text | None = None
    seed: int | None = None
    actions: list[ActionDoc] = field(default_factory=list)
    goal_scene: SceneDoc | None = None
    timings: dict[str, Number] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    execution: ExecutionDoc | None = None

    def __post_init__(self) -> None:
        if self.actions and self.status != "solved":
            raise FieldError("actions", f"a plan with status '{self.status}' has no actions (only a solved plan has)")
        written = "timeout" if self.outcome in ("gave-up", "error") else self.outcome
        if self.outcome is not None and written != self.status:
            raise FieldError("outcome", f"outcome '{self.outcome}' does not go with status '{self.status}'")


# -- trajectory (motion.md, "Trajectory file") ----------------------------------------

SEGMENT_KINDS = ("transit", "approach", "retreat", "transfer", "open", "close")


class HoldingDoc(_Doc, kw_only=True):
    """The held object and its pose in the tool frame."""

    object: Id
    grasp: Pose


class SegmentDoc(_Doc, kw_only=True):
    """One segment: the action it serves, its kind, base station, grip and joint path."""

    action: Index
    kind: Literal["transit", "approach", "retreat", "transfer", "open", "close"]
    base: Index = 0
    holding: HoldingDoc | None = None
    gripper: Annotated[float, Meta(ge=0, le=_MAX_FLOAT)] | None = None
    path: Annotated[list[list[Number]], Meta(min_length=1)]
    time: list[Number] | None = None
    timing: Literal["toppra", "toppra-relaxed", "toppra-velocity", "constant-speed"] | None = None
    """How ``time`` was found (optional): TOPP-RA, TOPP-RA with relaxed limits or speed limits only, constant speed."""


class TrajectoryDoc(_Doc, kw_only=True):
    """A ``cgplus-trajectory/1`` document."""

    format: Literal["cgplus-trajectory/1"]
    description: Text | None = None
    status: Literal["solved", "unreachable", "timeout"]
    reason: Text | None = None
    joints: Annotated[list[Name], Meta(min_length=1)]
    segments: list[SegmentDoc] = field(default_factory=list)
    timings: dict[str, Number] = field(default_factory=dict)


def dump(record: Struct, *, exclude_none: bool = False) -> Any:
    """The JSON-ready form of a record, with the file's field names (``class``, ``in``, ``from``, ``type``)."""
    out = msgspec.to_builtins(record)
    return _without_none(out) if exclude_none else out


def _without_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_without_none(v) for v in value]
    return value


# -- errors -----------------------------------------------------------------------
#
# msgspec validates fast but says what is wrong in its own words. When it
# refuses a document, the document is walked again beside the record types,
# in msgspec's order (a record's fields in the document's order, then its
# missing fields, then the record's own check), each subtree that msgspec
# accepts skipped; the first value that breaks its type is described in the
# formats' words, with its JSON path (``$.objects[2].geometry[0].size``).

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _key_step(key: Any) -> str:
    key = str(key)
    return f".{key}" if _KEY.match(key) else f"[{key!r}]"


class _Bad(Exception):
    """The first violation of a document: ``message`` about the value at the JSON path ``path``."""

    def __init__(self, message: str, path: str):
        super().__init__(message)
        self.message = message
        self.path = path


def _unwrap(annotation: Any) -> tuple[Any, list[Meta]]:
    """``Annotated[T, Meta, ...]`` to ``T`` and its metas (outermost first)."""
    metas: list[Meta] = []
    while typing.get_origin(annotation) is Annotated:
        metas.extend(m for m in annotation.__metadata__ if isinstance(m, Meta))
        annotation = annotation.__origin__
    return annotation, metas


def _is_union(bare: Any) -> bool:
    return typing.get_origin(bare) in (typing.Union, types.UnionType)


def _members(annotation: Any) -> list[Any]:
    """The alternatives of a union, nested unions flattened (``None`` kept), or the annotation alone."""
    bare, _ = _unwrap(annotation)
    if not _is_union(bare):
        return [annotation]
    return [m for a in typing.get_args(bare) for m in _members(a)]


def _is_struct(t: Any) -> bool:
    return isinstance(t, type) and issubclass(t, Struct)


def _kind(annotation: Any) -> str | None:
    """msgspec's name of the JSON kind ``annotation`` takes (``None`` for any)."""
    bare, _ = _unwrap(annotation)
    if bare is type(None):
        return "null"
    if typing.get_origin(bare) is Literal:
        return {str: "str", int: "int", bool: "bool"}.get(type(typing.get_args(bare)[0]), "str")
    if _is_struct(bare) or bare is dict or typing.get_origin(bare) is dict:
        return "object"
    if bare is list or typing.get_origin(bare) is list:
        return "array"
    return {float: "float", int: "int", str: "str", bool: "bool"}.get(bare)


def _fits(annotation: Any, node: Any) -> bool:
    """Whether the document's value ``node`` has the JSON kind of ``annotation`` (msgspec's strict mode)."""
    kind = _kind(annotation)
    if kind is None:
        return True
    if isinstance(node, bool):
        return kind == "bool"
    return {
        "null": node is None,
        "str": isinstance(node, str),
        "int": isinstance(node, int),
        "float": isinstance(node, (int, float)),
        "bool": False,
        "object": isinstance(node, dict),
        "array": isinstance(node, list),
    }[kind]


def _said(levels: tuple[list[Meta], ...], *, length: bool = False) -> str | None:
    """The message the annotations at a value give for it (outermost first; for a wrong length, innermost first)."""
    for metas in levels[:: -1 if length else 1]:
        for m in metas:
            if m.extra and "message" in m.extra and (not length or m.min_length is not None):
                return m.extra["message"]
    return None


def _literals(site: Any) -> list[Any]:
    out: list[Any] = []
    for m in _members(site):
        bare, _ = _unwrap(m)
        if typing.get_origin(bare) is Literal:
            out += list(typing.get_args(bare))
    return out


_TYPES = {
    "float": "a number",
    "int": "an integer",
    "str": "a string",
    "bool": "true or false",
    "array": "a list",
    "object": "an object",
}


def _tail(node: Any) -> str:
    scalar = isinstance(node, (int, float, str, bool)) or node is None
    return f", got {_short(node)}" if scalar else ""


def _wrong_kind(site: Any, levels: tuple[list[Meta], ...], node: Any, path: str) -> _Bad:
    """A value of the wrong JSON kind: the field's own message, its literals, or the kinds it takes."""
    said = _said(levels)
    if said:
        return _Bad(said, path)
    tail = _tail(node)
    if literals := _literals(site):
        return _Bad(f"must be {' or '.join(repr(v) for v in literals)}{tail}", path)
    wanted = list(dict.fromkeys(k for k in map(_kind, _members(site)) if k not in (None, "null")))
    if len(wanted) == 1:
        return _Bad(f"must be {_TYPES[wanted[0]]}{tail}", path)
    return _Bad(f"must be one of: {', '.join(_TYPES.get(w, w) for w in wanted)}{tail}", path)


def _accepts(annotation: Any, node: Any) -> bool:
    try:
        msgspec.convert(node, annotation, strict=True)
    except msgspec.ValidationError:
        return False
    return True


def _walk(annotation: Any, node: Any, path: str, levels: tuple[list[Meta], ...] = (), site: Any = None) -> None:
    """Raise :class:`_Bad` for the first value under ``node`` that ``annotation`` refuses.

    ``levels`` are the metas of the unions above at the same value and
    ``site`` the annotation the value had before the unions were entered
    (their messages and literals describe a wrong value).
    """
    bare, metas = _unwrap(annotation)
    levels = (*levels, metas)
    site = annotation if site is None else site
    if bare is Any:
        return
    if _is_union(bare):
        members = list(typing.get_args(bare))
        if node is None and type(None) in members:
            return
        members = [m for m in members if m is not type(None)]
        if len(members) == 1:  # an optional value: what it is when given
            return _walk(members[0], node, path, levels, site)
        fitting = [m for m in members if _fits(m, node)]
        if not fitting:
            raise _wrong_kind(site, levels, node, path)
        tagged = [m for m in fitting if _is_struct(_unwrap(m)[0]) and _unwrap(m)[0].__struct_config__.tag]
        if len(tagged) > 1:
            return _walk_tagged(tagged, node, path)
        return _walk(fitting[0], node, path, levels, site)
    if not _fits(bare, node):
        raise _wrong_kind(site, levels, node, path)
    if _is_struct(bare):
        if bare.__struct_config__.tag is not None:
            return _walk_tagged([bare], node, path)
        return _walk_struct(bare, node, path)
    constraints = {k: getattr(m, k) for m in metas for k in _CONSTRAINTS if getattr(m, k) is not None}
    origin = typing.get_origin(bare)
    if typing.get_origin(bare) is Literal:
        if node not in typing.get_args(bare):
            said = _said(levels)
            tail = _tail(node)
            expected = " or ".join(repr(v) for v in _literals(site))
            raise _Bad(f"{said}{tail}" if said else f"must be {expected}{tail}", path)
    elif bare in (float, int):
        _walk_number(bare, node, path, constraints)
    elif bare is str:
        if "pattern" in constraints and not re.search(constraints["pattern"], node):
            raise _Bad(f"must be an identifier matching [A-Za-z0-9_.-]+{_tail(node)}", path)
        if "min_length" in constraints and len(node) < constraints["min_length"]:
            raise _Bad("must not be empty", path)
    elif origin in (list, dict) or bare in (list, dict):
        _walk_length(node, path, constraints, levels)
        args = typing.get_args(bare)
        if isinstance(node, list):
            item = args[0] if args else Any
            for i, v in enumerate(node):
                if not _accepts(item, v):
                    _walk(item, v, f"{path}[{i}]")
        else:
            key, value = args if args else (Any, Any)
            for k, v in node.items():  # each key, then its value, as msgspec does
                _walk(key, k, path + _key_step(k))
                if not _accepts(value, v):
                    _walk(value, v, path + _key_step(k))


_CONSTRAINTS = ("gt", "ge", "lt", "le", "pattern", "min_length", "max_length")


def _walk_number(kind: type, node: Any, path: str, constraints: dict) -> None:
    tail = _tail(node)
    if kind is float and isinstance(node, int) and abs(node) > _MAX_FLOAT:
        raise _Bad(f"must be a finite number{tail}", path)
    for op in ("gt", "ge", "lt", "le"):
        bound = constraints.get(op)
        if bound is None or getattr(operator, op)(node, bound):
            continue
        if isinstance(node, float) and not math.isfinite(node):
            raise _Bad(f"must be a finite number (NaN and infinity are not allowed){tail}", path)
        if op == "ge" and bound > 0 and node <= 0:
            raise _Bad(f"must be > 0{tail}", path)  # the formats: sizes, scales and masses are > 0
        words = {"ge": "at least", "gt": ">", "le": "at most", "lt": "<"}[op]
        raise _Bad(f"must be {words} {float(bound):g}{tail}", path)


def _walk_length(node: Any, path: str, constraints: dict, levels: tuple[list[Meta], ...]) -> None:
    size = len(node)
    low, high = constraints.get("min_length"), constraints.get("max_length")
    if low is not None and size < low:
        said = _said(levels, length=True)
        raise _Bad(said or f"must have at least {low} item{'' if low == 1 else 's'}, got {size}", path)
    if high is not None and size > high:
        said = _said(levels, length=True)
        raise _Bad(said or f"must have at most {high} items, got {size}", path)


def _walk_tagged(kinds: list[type], node: dict, path: str) -> None:
    """A record of one of several kinds, told apart by its ``type`` (the tag field)."""
    field_name = kinds[0].__struct_config__.tag_field
    at = path + _key_step(field_name)
    if field_name not in node:
        raise _Bad("required field is missing", at)
    tag = node[field_name]
    if not isinstance(tag, str):
        raise _Bad(f"must be a string{_tail(tag)}", at)
    chosen = [k for k in kinds if k.__struct_config__.tag == tag]
    if not chosen:
        tags = ", ".join(repr(k.__struct_config__.tag) for k in kinds)
        raise _Bad(f"unknown type {_short(tag)}, expected one of {tags}", at)
    _walk_struct(chosen[0], node, path)


def _walk_struct(cls: type, node: dict, path: str) -> None:
    """A record: its fields in the document's order, then the missing ones, then its own check."""
    config = cls.__struct_config__
    fields = {f.encode_name: f for f in msgspec.structs.fields(cls)}
    for key, value in node.items():
        if config.tag is not None and key == config.tag_field:
            continue
        f = fields.get(key)
        if f is None:
            raise _Bad("unknown field (docs/formats.md lists the fields allowed here)", path + _key_step(key))
        if not _accepts(f.type, value):
            _walk(f.type, value, path + _key_step(key))
    for name, f in fields.items():
        if f.required and name not in node:
            raise _Bad("required field is missing", path + _key_step(name))
    try:
        msgspec.convert(node, cls, strict=True)
    except msgspec.ValidationError as exc:  # the record's own check (__post_init__): its exception says what
        text = str(exc.__cause__ if exc.__cause__ is not None else exc)
        if text.startswith("@"):  # a FieldError naming its field
            name, _, message = text[1:].partition(": ")
            raise _Bad(message, path + _key_step(name)) from None
        raise _Bad(text, path) from None


def input_error(model: type, doc: Any, file: str | None = None, prefix: str = "$") -> InputError:
    """The :class:`InputError` for the first value of ``doc`` that ``model`` refuses."""
    try:
        _walk(model, doc, prefix)
    except _Bad as bad:
        return InputError(" ".join(bad.message.split()), path=bad.path, file=file)
    try:  # not found by the walk (it follows msgspec's rules): msgspec's own words
        msgspec.convert(doc, model, strict=True)
    except msgspec.ValidationError as exc:
        return InputError(str(exc), path=prefix, file=file)
    raise ValueError("the document is valid")


def validate(model: type, doc: Any, file: str | None = None, prefix: str = "$") -> Any:
    """Validate ``doc`` against ``model``; raise a one-line :class:`InputError` if it breaks it."""
    if not isinstance(doc, dict):
        raise InputError(f"must be a JSON object, got {type(doc).__name__}", path=prefix, file=file)
    try:
        return msgspec.convert(doc, model, strict=True)
    except msgspec.ValidationError:
        plain = _plain(doc)  # a document built in Python may hold numpy numbers or tuples: as JSON would have them
        if plain is not doc:
            return validate(model, plain, file, prefix)
        raise input_error(model, doc, file, prefix) from None


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists, tuples as lists; itself if none."""
    if isinstance(value, dict):
        items = {k: _plain(v) for k, v in value.items()}
        return items if any(items[k] is not value[k] for k in value) else value
    if isinstance(value, (list, tuple)):
        items = [_plain(v) for v in value]
        return items if isinstance(value, tuple) or any(a is not b for a, b in zip(items, value)) else value
    if isinstance(value, (np.generic, np.ndarray)):
        return _plain(value.tolist())
    return value
