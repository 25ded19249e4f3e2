"""The declarative schema behind defaults.yaml (docs/config.md): each section is a frozen,
strictly typed :class:`Section` whose fields give a key's type, bounds and the C++ struct field it
fills; the values live only in defaults.yaml, validated once, when it is loaded. Keys of one type
are declared together (``__keys__ = {Pos: "a b"}``); a key ending in ``_deg`` reads in radians
under its name without the suffix; ``to_core()`` fills the section's C++ struct (``core_struct``)
with the fields of the same name or the one ``Core(name, scale)`` names (dotted: a nested
struct); a ``py()`` type stays in Python.
"""

from __future__ import annotations

import copy
import math
import sys
from collections.abc import Callable, Mapping
from typing import Annotated, Any, ClassVar, NamedTuple, TypeVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from taskgrasp import _core
from taskgrasp.errors import InvalidInputError, UnknownNameError

__all__ = ["UNKNOWN_NAME", "Section", "section", "Core", "py", "merge", "validate", "Pos", "NonNeg",
           "Prob", "Unit", "Count", "PosInt", "Vec2", "Vec3", "PosVec3", "Names", "radians_of"]

#: error type of a name outside its set (raised as UnknownNameError)
UNKNOWN_NAME = "unknown_name"

Pos = Annotated[float, Field(gt=0)]                  #: > 0
NonNeg = Annotated[float, Field(ge=0)]               #: >= 0
Prob = Annotated[float, Field(gt=0, lt=1)]           #: a probability strictly inside (0, 1)
Unit = Annotated[float, Field(ge=0, le=1)]           #: a share in [0, 1]
Count = Annotated[int, Field(ge=0)]                  #: an integer >= 0
PosInt = Annotated[int, Field(ge=1)]                 #: an integer >= 1
Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
PosVec3 = tuple[Pos, Pos, Pos]
Names = tuple[str, ...]


class Core(NamedTuple):
    """Type metadata: the key fills C++ struct field ``name`` (None: none), times ``scale``."""
    name: str | None
    scale: float = 1.0


def py(tp: Any) -> Any:
    """``tp`` for a key the Python side reads but no C++ struct holds."""
    return Annotated[tp, Core(None)]


def radians_of(value: Any) -> Any:
    """Degrees -> radians through numbers, tuples and mappings; None (a setting that is off) stays None."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        return {k: radians_of(v) for k, v in value.items()}
    return tuple(radians_of(v) for v in value) if isinstance(value, tuple) else math.radians(value)


def as_tuples(value: Any) -> Any:
    """YAML lists -> tuples, recursively (the schema's sequences are tuples)."""
    if isinstance(value, Mapping):
        return {k: as_tuples(v) for k, v in value.items()}
    return tuple(as_tuples(v) for v in value) if isinstance(value, (list, tuple)) else value


class _Declared(type(BaseModel)):  # type: ignore[misc]
    """Section's metaclass: the keys of ``__keys__`` become fields (before the annotated ones)."""

    def __new__(mcs, name: str, bases: tuple, ns: dict[str, Any], **kw: Any) -> Any:
        grouped = {key: tp for tp, keys in ns.pop("__keys__", {}).items() for key in keys.split()}
        ns["__annotations__"] = {**grouped, **ns.get("__annotations__", {})}
        return super().__new__(mcs, name, bases, ns, **kw)


class Section(BaseModel, metaclass=_Declared):
    """One section (or sub-section) of defaults.yaml, frozen and strictly typed: no coercion
    of strings or booleans into numbers, no unknown key, no NaN or infinity."""
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    #: name of the bound C++ parameter struct (in ``taskgrasp._core``) this section fills
    core_struct: ClassVar[str | None] = None
    #: rules across a section's keys: {message (``{s}`` is the section): holds(section)}
    __checks__: ClassVar[Mapping[str, Callable[[Any], bool]]] = {}

    @model_validator(mode="after")
    def _rules(self) -> "Section":
        for message, holds in type(self).__checks__.items():
            if not holds(self):
                raise ValueError(message.format(s=self))
        return self

    def __getattr__(self, name: str) -> Any:  # ``fov`` is ``fov_deg`` in rad
        if name + "_deg" in type(self).model_fields:
            return radians_of(getattr(self, name + "_deg"))
        return super().__getattr__(name)  # type: ignore[misc]

    def yaml(self) -> dict[str, Any]:
        """The section as its YAML keys and values (degrees as given), for overlays."""
        return self.model_dump()

    def overridden(self, overrides: Mapping[str, Any], where: str) -> "Section":
        """A copy with ``overrides`` (YAML keys, nested mappings merged key by key) applied and
        validated; errors name ``where``."""
        return validate(type(self), merge(self.yaml(), overrides, where + "."), where)

    def to_core(self, **extra: Any) -> Any:
        """The C++ parameter struct of this section, filled from its fields (then ``extra``:
        struct fields the caller sets, such as ``threads``, or overrides; None leaves a field)."""
        if self.core_struct is None:
            raise TypeError(f"{type(self).__name__} fills no C++ struct")
        struct = getattr(_core, self.core_struct)()
        for name, info in type(self).model_fields.items():
            attr = name.removesuffix("_deg")
            target = next((m for m in info.metadata if isinstance(m, Core)), Core(attr))
            value = getattr(self, attr)
            if target.name is None or (isinstance(value, Section) and value.core_struct is None):
                continue
            value = value.to_core() if isinstance(value, Section) else value
            _assign(struct, target.name, value * target.scale if target.scale != 1.0 else value)
        for key, value in extra.items():
            if value is not None:  # None: the section's own value (a call's optional override)
                _assign(struct, key, value)
        return struct


def section(name: str, keys: Mapping[Any, str], doc: str = "", core_struct: str | None = None,
            checks: Mapping[str, Callable[[Any], bool]] | None = None, base: type[Section] = Section) -> Any:
    """A section that is only keys (``__keys__``), declared in one statement; it is defined in
    the calling module (as ``namedtuple`` does), so that it pickles."""
    ns = {"__keys__": keys, "__doc__": doc, "__checks__": checks or {}, "__qualname__": name,
          "__module__": sys._getframe(1).f_globals["__name__"], "__annotations__": {}}
    return _Declared(name, (base,), ns | ({"core_struct": core_struct} if core_struct else {}))


def _assign(struct: Any, path: str, value: Any) -> None:
    """struct.<path> = value; a dotted path fills a nested struct (read, set, written back, as
    pybind11 returns nested structs by value); a name of a bound enum becomes its member."""
    head, _, rest = path.partition(".")
    current = getattr(struct, head)
    members = getattr(type(current), "__members__", None)
    if rest:
        _assign(current, rest, value)
        value = current
    elif members is not None and isinstance(value, str):
        value = members[value]
    elif isinstance(value, tuple):
        value = list(value)
    elif isinstance(current, int) and isinstance(value, float) and value.is_integer():
        value = int(value)  # a scaled count (MiB -> bytes)
    setattr(struct, head, value)


def merge(base: Mapping[str, Any], override: Mapping[str, Any], path: str = "", strict: bool = True,
          open_paths: tuple[str, ...] = ()) -> dict[str, Any]:
    """``base`` overlaid by ``override``, nested mappings key by key; ``strict`` (but inside
    ``open_paths``, such as ``"mission.grasp."``): a key ``base`` lacks is an error (a value may
    still replace a mapping when not strict, as ``{values: [...]}`` replaces a range)."""
    out, strict = copy.deepcopy(dict(base)), strict and not path.startswith(open_paths)
    for key, value in override.items():
        where = f"{path}{key}"
        if key not in out:
            if strict:
                raise InvalidInputError(f"unknown configuration key '{where}'; known: {sorted(out)}")
            out[key] = copy.deepcopy(value)
        elif isinstance(out[key], Mapping) and (strict or isinstance(value, Mapping)):
            if not isinstance(value, Mapping):
                raise InvalidInputError(f"configuration key '{where}' must be a mapping, got {value!r}")
            out[key] = merge(out[key], value, where + ".", strict, open_paths)
        else:
            out[key] = value
    return out


S = TypeVar("S", bound=Section)

#: pydantic error types that mean "a name outside the accepted set" (UnknownNameError)
_NAME_ERRORS = {"literal_error", "enum", UNKNOWN_NAME}
#: pydantic's tags for the members of a union (not keys of the file)
_UNION_TAGS = {"float", "int", "str", "bool", "tuple", "dict", "list"}


def validate(model: type[S], data: Any, where: str = "") -> S:
    """``data`` (YAML values) as ``model``; the first schema error as a typed error that names
    the key (``where`` before it)."""
    try:
        return model.model_validate(as_tuples(data))
    except ValidationError as exc:
        raise _typed(exc, where) from None


def _key(loc: tuple) -> str:
    """A YAML key path from pydantic's error location: names joined by dots, sequence indices in
    brackets; the tags pydantic adds for a union's members (``literal['auto']``, ``float``) left out."""
    out = ""
    for part in loc:
        if isinstance(part, int) or (part.isidentifier() and not (out and part in _UNION_TAGS)):
            out += f"[{part}]" if isinstance(part, int) else f".{part}" if out else part
    return out


def _typed(exc: ValidationError, where: str) -> InvalidInputError:
    errors = exc.errors()
    loc = _key(errors[0]["loc"])
    key = f"{where}.{loc}" if where and loc else (where or loc)
    if errors[0]["type"] == "extra_forbidden":
        return InvalidInputError(f"unknown configuration key '{key}'")
    # A union's members each report on the same key: say what any of them would take.
    same = [(_key(e["loc"]), e) for e in errors if _key(e["loc"]).startswith(loc)]
    msgs = dict.fromkeys(k[len(loc):] + (": " if k != loc else "") + (e["msg"][0].lower() + e["msg"][1:])
                         .removeprefix("value error, ") for k, e in same)
    # a name outside its set: a string a Literal or enum refused, or our own validators' verdict
    named = any(e["type"] == UNKNOWN_NAME or (e["type"] in _NAME_ERRORS and isinstance(e.get("input"), str))
                for _, e in same)
    cls, msg, given = UnknownNameError if named else InvalidInputError, " or ".join(msgs), errors[0].get("input")
    if isinstance(given, Mapping):  # a check across a section's keys names them in its message
        return cls(f"configuration section '{key}': {msg}" if key else msg)
    return cls(f"configuration key '{key}': {msg}, got {given!r}")
