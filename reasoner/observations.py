"""The data model shared by perception, the reasoner and the executors.

Every value is an immutable pydantic v2 model: validated on construction, hashable, printable,
JSON round-trippable (``model_dump_json`` / ``model_validate_json``) and exportable as JSON
Schema (``json_schemas()``) so that third-party plugin authors can validate their output.
"""
from __future__ import annotations

import enum
import math
import numbers
import re
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel as _PydanticModel
from pydantic import ConfigDict, Field, TypeAdapter, field_validator, model_serializer, model_validator
from pydantic import ValidationError as PydanticValidationError

from .errors import ParseError, ValidationError

__all__ = [
    "Hand", "HAND_ALIASES", "parse_hand", "is_hand", "GraspClass", "ImageGrasp", "RobotGrasp",
    "SkeletonGrasp", "grasp_class", "image_to_robot", "skeleton_to_image", "skeleton_to_robot",
    "parse_robot_grasp", "Belief", "Triplet", "VisualSentence", "ConsequenceKind", "Consequence",
    "Command", "Plan", "Observation", "Episode", "CommandResult", "ExecutionReport",
    "json_schemas", "validation_message", "parse_observation", "json_kind", "json_text",
    "belief_from_json", "visual_sentence_from_json", "command_from_parts",
]

_FROZEN = ConfigDict(frozen=True, extra="forbid")


class BaseModel(_PydanticModel):
    """A pydantic model whose validation failures are ``reasoner.errors.ValidationError``."""

    def __init__(self, /, **data):
        try:
            super().__init__(**data)
        except PydanticValidationError as exc:
            raise ValidationError(f"invalid {type(self).__name__}: {validation_message(exc)}") from None

    @classmethod
    def model_validate(cls, obj, **kw):
        try:
            return super().model_validate(obj, **kw)
        except PydanticValidationError as exc:
            raise ValidationError(f"invalid {cls.__name__}: {validation_message(exc)}") from None

    @classmethod
    def model_validate_json(cls, data, **kw):
        try:
            return super().model_validate_json(data, **kw)
        except PydanticValidationError as exc:
            raise ValidationError(f"invalid {cls.__name__}: {validation_message(exc)}") from None
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


# --------------------------------------------------------------------------- hands

class Hand(str, enum.Enum):
    """The two hands of SPEC §1 (abbreviated LH, RH in commands)."""
    LEFT = "LeftHand"
    RIGHT = "RightHand"

    def __str__(self) -> str:
        return self.value

    @property
    def short(self) -> str:
        return {"LeftHand": "LH", "RightHand": "RH"}[self.value]


HAND_ALIASES = {"LeftHand": Hand.LEFT, "LH": Hand.LEFT, "RightHand": Hand.RIGHT, "RH": Hand.RIGHT}
_HANDLIKE = re.compile(r"^[A-Z][A-Za-z]*Hand$")


def is_hand(name: str) -> bool:
    """True for a known hand name or abbreviation (``LeftHand``, ``RH``, …)."""
    return name in HAND_ALIASES


def parse_hand(name: str) -> Hand:
    """The Hand a name denotes; a hand-like name that is no known hand is an error."""
    try:
        return HAND_ALIASES[name]
    except KeyError:
        raise ValidationError(f"unknown hand {name!r} (known: LeftHand, RightHand, LH, RH)") from None


# --------------------------------------------------------------------------- grasp types

class GraspClass(str, enum.Enum):
    """The top split shared by every grasp taxonomy (and the action intentions of SPEC §1)."""
    POWER = "power"
    PRECISION = "precision"
    REST = "rest"


class ImageGrasp(str, enum.Enum):
    """The seven grasp types recognised from images [thesis 2.3.1]."""
    POWER_CYLINDRICAL = "power_cylindrical"   # PoC
    POWER_SPHERICAL = "power_spherical"       # PoS in the 7-type set
    POWER_HOOK = "power_hook"                 # PoH
    PRECISION_PINCH = "precision_pinch"       # PrP
    PRECISION_TRIPOD = "precision_tripod"     # PrT
    PRECISION_LUMBRICAL = "precision_lumbrical"  # PrL in the 7-type set
    REST = "rest_or_extension"                # RoE

    @property
    def code(self) -> str:
        return _IMAGE_CODES[self]


class RobotGrasp(str, enum.Enum):
    """The six grasp types of robot commands [thesis 7.3.1.2]."""
    POWER_SMALL = "power_small"               # PoS in commands
    POWER_LARGE = "power_large"               # PoL
    POWER_SPHERICAL = "power_spherical"       # PoP
    PRECISION_SMALL = "precision_small"       # PrS
    PRECISION_LARGE = "precision_large"       # PrL in commands
    REST = "rest"                             # Rest

    @property
    def code(self) -> str:
        return _ROBOT_CODES[self]


class SkeletonGrasp(str, enum.Enum):
    """The four types found on a tracked hand skeleton [thesis 5.3.4]."""
    REST = "rest"
    FIRM = "firm"
    DELICATE = "delicate"
    EXTENSION = "extension"


_IMAGE_CODES = {ImageGrasp.POWER_CYLINDRICAL: "PoC", ImageGrasp.POWER_SPHERICAL: "PoS",
                ImageGrasp.POWER_HOOK: "PoH", ImageGrasp.PRECISION_PINCH: "PrP",
                ImageGrasp.PRECISION_TRIPOD: "PrT", ImageGrasp.PRECISION_LUMBRICAL: "PrL",
                ImageGrasp.REST: "RoE"}
_ROBOT_CODES = {RobotGrasp.POWER_SMALL: "PoS", RobotGrasp.POWER_LARGE: "PoL",
                RobotGrasp.POWER_SPHERICAL: "PoP", RobotGrasp.PRECISION_SMALL: "PrS",
                RobotGrasp.PRECISION_LARGE: "PrL", RobotGrasp.REST: "Rest"}
_ROBOT_BY_CODE = {code: g for g, code in _ROBOT_CODES.items()}

_CLASS = {
    ImageGrasp.POWER_CYLINDRICAL: GraspClass.POWER, ImageGrasp.POWER_SPHERICAL: GraspClass.POWER,
    ImageGrasp.POWER_HOOK: GraspClass.POWER, ImageGrasp.PRECISION_PINCH: GraspClass.PRECISION,
    ImageGrasp.PRECISION_TRIPOD: GraspClass.PRECISION,
    ImageGrasp.PRECISION_LUMBRICAL: GraspClass.PRECISION, ImageGrasp.REST: GraspClass.REST,
    RobotGrasp.POWER_SMALL: GraspClass.POWER, RobotGrasp.POWER_LARGE: GraspClass.POWER,
    RobotGrasp.POWER_SPHERICAL: GraspClass.POWER, RobotGrasp.PRECISION_SMALL: GraspClass.PRECISION,
    RobotGrasp.PRECISION_LARGE: GraspClass.PRECISION, RobotGrasp.REST: GraspClass.REST,
    SkeletonGrasp.FIRM: GraspClass.POWER, SkeletonGrasp.DELICATE: GraspClass.PRECISION,
    SkeletonGrasp.EXTENSION: GraspClass.REST, SkeletonGrasp.REST: GraspClass.REST,
}

# Mapping between taxonomies (documented choices where the thesis gives none):
# a cylindrical wrap closes around a handle (small diameter); a hook carries a large handle;
# pinch and tripod hold small things between finger tips; lumbrical holds flat, large ones.
_IMAGE_TO_ROBOT = {
    ImageGrasp.POWER_CYLINDRICAL: RobotGrasp.POWER_SMALL, ImageGrasp.POWER_HOOK: RobotGrasp.POWER_LARGE,
    ImageGrasp.POWER_SPHERICAL: RobotGrasp.POWER_SPHERICAL,
    ImageGrasp.PRECISION_PINCH: RobotGrasp.PRECISION_SMALL,
    ImageGrasp.PRECISION_TRIPOD: RobotGrasp.PRECISION_SMALL,
    ImageGrasp.PRECISION_LUMBRICAL: RobotGrasp.PRECISION_LARGE, ImageGrasp.REST: RobotGrasp.REST,
}
# The skeleton's extension grasp (flat, open hand pushing) has no closure: it maps to rest.
_SKELETON_TO_IMAGE = {
    SkeletonGrasp.REST: ImageGrasp.REST, SkeletonGrasp.FIRM: ImageGrasp.POWER_CYLINDRICAL,
    SkeletonGrasp.DELICATE: ImageGrasp.PRECISION_PINCH, SkeletonGrasp.EXTENSION: ImageGrasp.REST,
}


def grasp_class(grasp: ImageGrasp | RobotGrasp | SkeletonGrasp) -> GraspClass:
    """Power, precision or rest: the split that picks the robot's effector."""
    return _CLASS[grasp]


def image_to_robot(grasp: ImageGrasp) -> RobotGrasp:
    return _IMAGE_TO_ROBOT[grasp]


def skeleton_to_image(grasp: SkeletonGrasp) -> ImageGrasp:
    return _SKELETON_TO_IMAGE[grasp]


def skeleton_to_robot(grasp: SkeletonGrasp) -> RobotGrasp:
    return _IMAGE_TO_ROBOT[_SKELETON_TO_IMAGE[grasp]]


def parse_robot_grasp(text: str) -> RobotGrasp:
    """A robot grasp from its short code (``PoS``, ``PrL``, ``Rest``) or its name."""
    if text in _ROBOT_BY_CODE:
        return _ROBOT_BY_CODE[text]
    try:
        return RobotGrasp(text)
    except ValueError:
        known = ", ".join(list(_ROBOT_BY_CODE) + [g.value for g in RobotGrasp])
        raise ValidationError(f"unknown robot grasp type {text!r} (known: {known})") from None


# --------------------------------------------------------------------------- beliefs

class Belief(BaseModel):
    """A probability distribution over labels: non-negative, normalised on construction.

    JSON form is a plain object ``{label: p, ...}``. Labels are kept sorted, so equal
    distributions compare and hash equal.
    """
    model_config = _FROZEN
    p: dict[str, float]

    def __init__(self, p: dict[str, float] | None = None, /, **kw):
        super().__init__(**({"p": p} if p is not None else kw))

    @model_validator(mode="before")
    @classmethod
    def _accept_mapping(cls, data: Any) -> Any:
        if isinstance(data, dict) and not (set(data) == {"p"} and isinstance(data["p"], dict)):
            return {"p": data}
        return data

    @field_validator("p", mode="before")
    @classmethod
    def _numbers_only(cls, p: Any) -> Any:
        """Masses are numbers: a string ``"1"`` or a boolean ``true`` is refused, not coerced."""
        if isinstance(p, dict):
            if set(map(type, p.values())) <= _JSON_NUMBERS:  # JSON's numbers, without the ABC check
                return p
            for label, mass in p.items():
                kind = type(mass)
                if kind is float or kind is int:
                    continue
                if isinstance(mass, bool) or not isinstance(mass, numbers.Real):
                    # a ValueError, not a TypeError: pydantic reports only ValueError as a field's problem
                    raise ValueError(f"belief mass of {label!r} is a JSON {json_kind(mass)} "  # noqa: TRY004
                                     f"({json_text(mass)}), not a number")
        return p

    @field_validator("p")
    @classmethod
    def _normalise(cls, p: dict[str, float]) -> dict[str, float]:
        if not p:
            raise ValueError("a belief needs at least one label")
        values = p.values()
        if not (set(map(type, p)) <= _STR and "" not in p and all(map(math.isfinite, values)) and min(values) >= 0):
            _check_masses(p)  # the first bad label or mass, named
        try:
            total = math.fsum(p.values())
        except OverflowError:  # finite masses whose sum is not (1e308 + 1e308): scale by the largest first
            peak = max(p.values())
            total = math.fsum(m / peak for m in p.values())
            return {label: (p[label] / peak) / total for label in sorted(p)}
        if total <= 0:
            raise ValueError("belief has zero total mass")
        return _normalised(p, total)

    def __hash__(self) -> int:
        return hash(tuple(self.p.items()))

    @classmethod
    def __get_pydantic_json_schema__(cls, core_schema, handler):
        return {"type": "object", "title": "Belief", "minProperties": 1,
                "additionalProperties": {"type": "number", "minimum": 0},
                "description": "label -> probability mass (normalised on reading)"}

    @model_serializer
    def _as_mapping(self) -> dict[str, float]:  # the plain mapping is the JSON form
        return dict(self.p)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(self.p)

    def __getitem__(self, label: str) -> float:
        return self.p.get(label, 0.0)

    def argmax(self) -> str:
        """The most likely label; ties go to the alphabetically first label."""
        return max(self.p, key=lambda label: (self.p[label], [-ord(c) for c in label]))

    def top(self, k: int = 1) -> list[tuple[str, float]]:
        """The k most likely labels with their mass, most likely first (ties alphabetical)."""
        return sorted(self.p.items(), key=lambda kv: (-kv[1], kv[0]))[:k]

    def entropy(self) -> float:
        """Shannon entropy in nats."""
        return -math.fsum(q * math.log(q) for q in self.p.values() if q > 0)

    @classmethod
    def certain(cls, label: str) -> "Belief":
        return cls(p={label: 1.0})

    def __str__(self) -> str:
        return "{" + ", ".join(f"{k}: {v:.3g}" for k, v in self.top(len(self.p))) + "}"


_JSON_NUMBERS = frozenset({float, int})
_FLOAT = frozenset({float})
_STR = frozenset({str})
_EXACT_INT = 2 ** 53   # an int up to this size is the float of the same value


def _normalised(p: dict[str, float], total: float, ordered: bool = False) -> dict[str, float]:
    """``p`` (float masses, checked, summing to the positive finite ``total``) with its labels
    sorted and its masses divided by the total; already normalised (within 1e-9), the masses are
    kept exactly (a lossless JSON round trip). ``ordered``: the labels are known to be sorted."""
    if not ordered:
        labels = list(p)
        if labels != sorted(labels):   # JSON written by a Belief is in order already
            p = {label: p[label] for label in sorted(labels)}
    if abs(total - 1.0) <= 1e-9:
        return dict(p)
    return {label: mass / total for label, mass in p.items()}


_new = object.__new__
# the model's four slots, set through their own descriptors (a frozen model refuses setattr)
_SET_STATE, _SET_FIELDS, _SET_EXTRA, _SET_PRIVATE = (
    _PydanticModel.__dict__[name].__set__
    for name in ("__dict__", "__pydantic_fields_set__", "__pydantic_extra__", "__pydantic_private__"))


def _construct(cls: type, state: dict, fields_set: set[str] | frozenset[str]):
    """An instance of the pydantic model ``cls`` holding ``state`` (every field, in declaration
    order, each value already what validation makes of it), set as ``model_construct`` sets a
    model's state but without its per-field default handling. Only for values checked here.

    The fields set is always a fresh mutable ``set`` of its own, as pydantic makes it:
    ``model_copy(update=...)`` adds to it in place (a shared or frozen set would fail or leak)."""
    obj = _new(cls)
    _SET_STATE(obj, state)
    _SET_FIELDS(obj, set(fields_set))
    _SET_EXTRA(obj, None)
    _SET_PRIVATE(obj, None)
    return obj


def belief_from_json(p: Any) -> Belief:
    """``Belief(p)`` for a decoded JSON value: the same value and the same errors.

    A plainly valid mapping (non-empty string labels, finite non-negative numbers with a positive
    sum: what perception and ``model_dump_json`` write) is checked and normalised here, as the
    validators do, without pydantic's per-call machinery; anything else goes to ``Belief(p)``."""
    b = _plain_belief(p, decoded=True)
    return b if b is not None else Belief(p)


#: Label tuples found to be non-empty ``str`` labels in sorted order (as a Belief writes them), so
#: that a decoded belief with one of them (a stream's beliefs range over a few vocabularies) skips
#: those checks: at most ``_KNOWN_LABELS_MAX`` tuples of at most ``_KNOWN_LABELS_CHARS``
#: characters each (1 Mi characters in all), kept for the process (the first ones found).
_KNOWN_LABELS: dict[tuple, None] = {}
_KNOWN_LABELS_MAX = 64
_KNOWN_LABELS_CHARS = 1 << 14


def _plain_belief(p: Any, decoded: bool = False) -> Belief | None:
    """The Belief that ``Belief(p)`` makes of a plainly valid mapping ``p``, or None (then
    ``Belief(p)`` is the judge: it makes the value or raises its error).

    ``decoded``: ``p`` was decoded from JSON, whose object keys are ``str`` itself, so labels
    equal to a tuple of :data:`_KNOWN_LABELS` are those labels (a ``str`` subclass, which pydantic
    would make a ``str``, or an object claiming equality with a string cannot come from JSON)."""
    if type(p) is not dict or not p or ("p" in p and len(p) == 1):   # {"p": {...}} is the model's form
        return None
    masses = p.values()
    kinds = set(map(type, masses))
    if kinds != _FLOAT:   # ints as pydantic makes them floats; a boolean, a string, … are refused there
        if not kinds <= _JSON_NUMBERS or any(type(m) is int and not -_EXACT_INT <= m <= _EXACT_INT for m in masses):
            return None
        p = {label: float(m) for label, m in p.items()}
        masses = p.values()
    if decoded:
        labels = tuple(p)
        known = labels in _KNOWN_LABELS
    else:
        known = False
    if not ((known or (set(map(type, p)) <= _STR and "" not in p)) and min(masses) >= 0):
        return None
    if len(p) <= 100_000 and abs(sum(masses) - 1.0) <= 5e-10:
        # non-negative masses: the float sum is within len(p) * 2**-53 of the exact one, which is
        # then within 1e-9 of 1 as well: normalised, kept as they are (fsum, 3x dearer, not needed)
        total = 1.0
    else:
        try:
            total = math.fsum(masses)
        except (OverflowError, ValueError):   # finite masses of a sum past 1e308 (scaled there), inf - inf
            return None
        if not 0 < total < math.inf:   # a NaN or an infinite mass (NaN compares false), or all zero
            return None
    if decoded and not known and len(_KNOWN_LABELS) < _KNOWN_LABELS_MAX and labels == tuple(sorted(labels)) \
            and sum(map(len, labels)) <= _KNOWN_LABELS_CHARS:
        _KNOWN_LABELS[labels] = None
        known = True
    return _construct(Belief, {"p": _normalised(p, total, known)}, {"p"})


def _check_masses(p: dict) -> None:
    """Raise for the first label that is not a non-empty string or mass that is not finite and
    non-negative (the slow path of ``Belief._normalise``, taken only when one is bad)."""
    for label, mass in p.items():
        if not isinstance(label, str) or not label:
            raise ValueError(f"belief label {label!r} must be a non-empty string")
        if not math.isfinite(mass):
            raise ValueError(f"belief mass of {label!r} is {mass}, not a finite number")
        if mass < 0:
            raise ValueError(f"belief mass of {label!r} is negative ({mass})")


def _as_belief(v: Any) -> Any:
    """A belief field's value built here, so that a bad mass is reported under the field's name
    (a nested ``Belief`` raising on its own would lose it)."""
    if isinstance(v, dict):
        plain = _plain_belief(v)   # the value Belief(v) makes, when v is plainly valid
        if plain is not None:
            return plain
        try:
            return Belief(v)
        except ValidationError as exc:
            raise ValueError(exc.message.removeprefix("invalid Belief: ").removeprefix("field 'p': ")) from None
    return v


# --------------------------------------------------------------------------- observations

def _check_name(kind: str, value: str) -> str:
    if not isinstance(value, str) or not _NAME.match(value):
        raise ValueError(f"{kind} {value!r} is not a name (letters, digits, _ or -, not starting with a digit)")
    return value


class _Spanned(BaseModel):
    model_config = _FROZEN
    start: int | None = Field(default=None, ge=0, description="first frame (or observation index)")
    end: int | None = Field(default=None, ge=0, description="last frame, inclusive")

    @model_validator(mode="after")
    def _ordered(self):
        if self.start is not None and self.end is not None and self.end < self.start:
            raise ValueError(f"end ({self.end}) is before start ({self.start})")
        return self


class Triplet(_Spanned):
    """One observed (subject, action, patient): ``LeftHand Grasp Knife``, ``Knife Cut Eggplant``."""
    type: Literal["triplet"] = "triplet"
    subject: str
    action: str
    patient: str
    confidence: float = Field(default=1.0, ge=0.0, le=1.0)
    beliefs: dict[str, Belief] | None = None

    @field_validator("subject", "patient")
    @classmethod
    def _entity(cls, v: str) -> str:
        _check_name("entity", v)
        if v in HAND_ALIASES:
            return HAND_ALIASES[v].value
        if _HANDLIKE.match(v):
            raise ValueError(f"unknown hand {v!r} (known: LeftHand, RightHand)")
        return v

    @field_validator("action")
    @classmethod
    def _action(cls, v: str) -> str:
        return _check_name("action", v)

    @field_validator("beliefs", mode="before")
    @classmethod
    def _beliefs(cls, v: Any) -> Any:
        if not isinstance(v, dict):
            return v
        out = {}
        for key, belief in v.items():
            try:
                out[key] = _as_belief(belief)
            except ValueError as exc:
                raise ValueError(f"belief {key!r}: {exc}") from None
        return out

    def __hash__(self) -> int:
        return hash((self.subject, self.action, self.patient, self.start, self.end, self.confidence,
                     tuple(sorted((self.beliefs or {}).items()))))

    @property
    def subject_is_hand(self) -> bool:
        return self.subject in HAND_ALIASES

    def __str__(self) -> str:
        return f"{self.subject} {self.action} {self.patient}"


class VisualSentence(_Spanned):
    """SPEC §3: (LeftHand, GraspType1, Object1, Action, RightHand, GraspType2, Object2) beliefs."""
    type: Literal["visual_sentence"] = "visual_sentence"
    left_grasp: Belief
    left_object: Belief
    action: Belief
    right_grasp: Belief
    right_object: Belief
    id: str | None = None

    @field_validator("left_grasp", "left_object", "action", "right_grasp", "right_object", mode="before")
    @classmethod
    def _belief(cls, v: Any) -> Any:
        return _as_belief(v)

    def __hash__(self) -> int:
        return hash((self.left_grasp, self.left_object, self.action, self.right_grasp,
                     self.right_object, self.id, self.start, self.end))

    def __str__(self) -> str:
        return (f"LeftHand {self.left_grasp.argmax()} {self.left_object.argmax()} "
                f"{self.action.argmax()} RightHand {self.right_grasp.argmax()} {self.right_object.argmax()}")


_SENTENCE_BELIEFS = ("left_grasp", "left_object", "action", "right_grasp", "right_object")
_SENTENCE_KEYS = frozenset(VisualSentence.model_fields)
_TYPE = frozenset({"type"})


def visual_sentence_from_json(record: dict) -> VisualSentence:
    """``VisualSentence.model_validate({"type": "visual_sentence", **record})`` for a decoded
    JSONL record: the same value and the same errors.

    A plainly valid record (five plainly valid beliefs, a span of non-negative ints in order or
    none, a string id or none, no other field) is checked here once and built without pydantic's
    per-field validation; anything else goes to ``model_validate``, which makes it or names the
    problem."""
    vs = _plain_visual_sentence(record)
    return vs if vs is not None else VisualSentence.model_validate({"type": "visual_sentence", **record})


def _plain_visual_sentence(record: Any) -> VisualSentence | None:
    if type(record) is not dict or not _SENTENCE_KEYS.issuperset(record):
        return None
    get = record.get
    kind, start, end, ident = get("type", "visual_sentence"), get("start"), get("end"), get("id")
    if (type(kind) is not str or kind != "visual_sentence"
            or not (start is None or (type(start) is int and start >= 0))
            or not (end is None or (type(end) is int and end >= 0))
            or (start is not None and end is not None and end < start)
            or not (ident is None or type(ident) is str)):
        return None
    state = {"start": start, "end": end, "type": "visual_sentence"}
    for name in _SENTENCE_BELIEFS:
        belief = _plain_belief(get(name), decoded=True)
        if belief is None:
            return None
        state[name] = belief
    state["id"] = ident
    return _construct(VisualSentence, state, _TYPE.union(record))


class ConsequenceKind(str, enum.Enum):
    """The six object-centric consequences of SPEC §1."""
    DIVIDE = "DIVIDE"
    ASSEMBLE = "ASSEMBLE"
    CREATE = "CREATE"
    CONSUME = "CONSUME"
    TRANSFER = "TRANSFER"
    DEFORM = "DEFORM"


class Consequence(_Spanned):
    """An object-centric consequence detected over frames ``start..end``."""
    type: Literal["consequence"] = "consequence"
    kind: ConsequenceKind
    objects: tuple[str, ...] = Field(min_length=1)
    score: float = Field(default=1.0, ge=0.0, le=1.0)

    @field_validator("objects")
    @classmethod
    def _names(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(_check_name("object", o) for o in v)

    def __str__(self) -> str:
        return f"{self.kind.value}({', '.join(self.objects)})"


Observation = Annotated[Union[Triplet, VisualSentence, Consequence], Field(discriminator="type")]
_OBSERVATION = TypeAdapter(Observation)


# --------------------------------------------------------------------------- commands and plans

_COMMAND = re.compile(r"^\s*([A-Za-z][A-Za-z0-9]*)(?:_([A-Za-z][A-Za-z0-9_]*))?\s*\(\s*([^()]*?)\s*\)\s*$")


class Command(BaseModel):
    """An atomic robot command: ``Grasp_PoS(LeftHand, Knife)``, ``Cut(Knife, Tofu)``, ``Ungrasp(LeftHand, Knife)``.

    ``Grasp`` commands carry a 6-type robot grasp; the first argument of a Grasp/Ungrasp is a
    hand; an action's first argument is the tool (left-hand object), the second the patient.
    """
    model_config = _FROZEN
    action: str
    args: tuple[str, ...]
    grasp: RobotGrasp | None = None

    @model_validator(mode="after")
    def _check(self):
        _check_name("action", self.action)
        for a in self.args:
            _check_name("argument", a)
        if self.action == "Grasp":
            if self.grasp is None:
                raise ValueError("a Grasp command needs a grasp type (Grasp_PoS(...))")
        elif self.grasp is not None:
            raise ValueError(f"only Grasp commands carry a grasp type, not {self.action}")
        if self.action in ("Grasp", "Ungrasp"):
            if len(self.args) != 2:
                raise ValueError(f"{self.action} takes (hand, object), got {len(self.args)} arguments")
            parse_hand(self.args[0])
        return self

    @model_validator(mode="before")
    @classmethod
    def _from_text(cls, data: Any) -> Any:
        if isinstance(data, str):
            data = _command_fields(data)
        if isinstance(data, dict) and data.get("action") in ("Grasp", "Ungrasp"):
            args = tuple(data.get("args") or ())
            if args and args[0] in HAND_ALIASES:
                data = {**data, "args": (HAND_ALIASES[args[0]].value,) + args[1:]}
        return data

    @property
    def hand(self) -> Hand | None:
        return parse_hand(self.args[0]) if self.action in ("Grasp", "Ungrasp") else None

    @classmethod
    def parse(cls, text: str) -> "Command":
        """Parse the predicate form; errors name the text."""
        try:
            return cls.model_validate(_command_fields(text))
        except ValidationError as exc:
            raise ValidationError(f"bad command {text.strip()!r}: {exc.message}") from None

    def __str__(self) -> str:
        head = f"Grasp_{self.grasp.code}" if self.action == "Grasp" else self.action
        args = [HAND_ALIASES[a].value if a in HAND_ALIASES and self.action in ("Grasp", "Ungrasp") else a
                for a in self.args]
        return f"{head}({', '.join(args)})"


def _command_fields(text: str) -> dict:
    m = _COMMAND.match(text)
    if not m:
        raise ParseError(f"not a command: {text.strip()!r} (expected e.g. Grasp_PoS(LeftHand, Knife) or Cut(Knife, Tofu))")
    name, suffix, argtext = m.groups()
    args = tuple(a.strip() for a in argtext.split(",")) if argtext.strip() else ()
    if name == "Grasp":
        if not suffix:
            raise ParseError(f"{text.strip()!r}: a Grasp command needs its type, e.g. Grasp_PoS")
        return {"action": "Grasp", "grasp": parse_robot_grasp(suffix), "args": args}
    if suffix:
        name = f"{name}_{suffix}"
    return {"action": name, "args": args}


_HANDS = frozenset({"LeftHand", "RightHand"})
_COMMAND_FIELDS = frozenset({"action", "args"})
_GRASP_FIELDS = frozenset({"action", "args", "grasp"})


def command_from_parts(action: str, args: tuple[str, ...], grasp: RobotGrasp | None = None) -> Command:
    """``Command(action=action, args=args)`` (``grasp=grasp`` as well when given): the same value
    and the same errors. Parts that are plainly right (names, a tuple of names, a Grasp with its
    robot grasp and a hand's full name, no grasp on any other action) are checked here and the
    command built without pydantic's per-call machinery; anything else goes to ``Command``."""
    if (type(action) is str and type(args) is tuple and _NAME.match(action)
            and all(type(a) is str and _NAME.match(a) for a in args)):
        if action == "Grasp" or action == "Ungrasp":
            plain = (len(args) == 2 and args[0] in _HANDS
                     and (type(grasp) is RobotGrasp if action == "Grasp" else grasp is None))
        else:
            plain = grasp is None
        if plain:
            return _construct(Command, {"action": action, "args": args, "grasp": grasp},
                              _COMMAND_FIELDS if grasp is None else _GRASP_FIELDS)
    return Command(action=action, args=args) if grasp is None else Command(action=action, args=args, grasp=grasp)


class Plan(BaseModel):
    """Ordered commands with where they came from."""
    model_config = _FROZEN
    commands: tuple[Command, ...]
    source: Literal["observed", "reverse-parsed", "planned"] = "planned"
    goal: str | None = None

    def __str__(self) -> str:
        return "; ".join(str(c) for c in self.commands)

    @classmethod
    def parse(cls, text: str, source: str = "planned") -> "Plan":
        """A plan from ``cmd; cmd; ...`` or one command per line."""
        parts = [p for chunk in text.splitlines() for p in chunk.split(";")]
        return cls(commands=tuple(Command.parse(p) for p in parts if p.strip() and not p.strip().startswith("#")),
                   source=source)


# --------------------------------------------------------------------------- episodes and reports

class Episode(BaseModel):
    """A time-ordered stream of observations with its metadata."""
    model_config = _FROZEN
    observations: tuple[Observation, ...] = ()
    source: str | None = None
    frame_rate: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _time_ordered(self):
        last = None
        for i, obs in enumerate(self.observations):
            if obs.start is None:
                continue
            if last is not None and obs.start < last:
                raise ValueError(f"observation {i} starts at {obs.start}, before the previous one ({last})")
            last = obs.start
        return self

    def __hash__(self) -> int:
        return hash((self.observations, self.source, self.frame_rate))

    def triplets(self) -> list[Triplet]:
        return [o for o in self.observations if isinstance(o, Triplet)]


class CommandResult(BaseModel):
    model_config = _FROZEN
    command: str
    success: bool
    reason: str | None = None
    duration_s: float = Field(default=0.0, ge=0)
    position_error_m: float | None = None


class ExecutionReport(BaseModel):
    """What an executor did with a plan, command by command."""
    model_config = _FROZEN
    executor: str
    commands: tuple[CommandResult, ...]
    details: dict[str, str] = Field(default_factory=dict)

    @property
    def success(self) -> bool:
        return all(c.success for c in self.commands)

    def __hash__(self) -> int:
        return hash((self.executor, self.commands))

    def to_json(self) -> dict:
        return {"success": self.success, "executor": self.executor,
                "commands": [c.model_dump() for c in self.commands], "details": dict(self.details)}


def parse_observation(data: Any) -> Triplet | VisualSentence | Consequence:
    """Validate one observation given as a dict (``type`` defaults to ``triplet``)."""
    if isinstance(data, dict) and "type" not in data:
        data = {"type": "visual_sentence" if "left_grasp" in data else "triplet", **data}
    try:
        return _OBSERVATION.validate_python(data)
    except PydanticValidationError as exc:
        raise ValidationError(f"invalid observation: {validation_message(exc)}") from None


def json_kind(value: Any) -> str:
    """The JSON name of a decoded value's type, for messages: ``string``, ``boolean``, ``null``…"""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, numbers.Real):
        return "number"
    for types, name in (((str,), "string"), ((list, tuple), "array"), ((dict,), "object")):
        if isinstance(value, types):
            return name
    return type(value).__name__


def json_text(value: Any, limit: int = 40) -> str:
    """A value as JSON text, cut to ``limit`` characters, for messages."""
    import json
    try:
        text = json.dumps(value, ensure_ascii=False)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= limit else text[:limit - 1] + "…"


def validation_message(exc: PydanticValidationError) -> str:
    """One line per problem, naming the field: ``field 'beliefs.action': mass is negative``."""
    parts = []
    for err in exc.errors():
        loc = ".".join(str(x) for x in err["loc"] if x not in ("function-after", "function-before"))
        msg = err["msg"].removeprefix("Value error, ")
        parts.append(f"field {loc!r}: {msg}" if loc else msg)
    return "; ".join(parts)


def json_schemas() -> dict[str, dict]:
    """JSON Schemas of the public values, for plugin authors to validate their output."""
    models = {"Triplet": Triplet, "VisualSentence": VisualSentence, "Consequence": Consequence,
              "Command": Command, "Plan": Plan, "Episode": Episode, "ExecutionReport": ExecutionReport}
    out = {name: m.model_json_schema() for name, m in models.items()}
    out["Belief"] = Belief.model_json_schema()
    return out
