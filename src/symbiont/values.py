"""Frozen value classes made without the ``dataclasses`` module (start-up, issue 9).

``@frozen`` makes what ``@dataclass(frozen=True, slots=True)`` makes on Python 3.11: the same
``__init__`` (defaults, ``field(default_factory=...)``, ``init=False`` fields, ``__post_init__``),
``__repr__``, ``__eq__`` and ``__hash__`` over the fields that compare, ``__setattr__`` and
``__delattr__`` raising ``dataclasses.FrozenInstanceError``, ``__slots__``, ``__match_args__``,
pickling and copying; a method the class defines itself is kept, as ``dataclass`` keeps it.
``dataclasses.fields``, ``replace``, ``asdict`` and ``is_dataclass`` work on it: its
``__dataclass_fields__`` are made, importing ``dataclasses``, the first time they are asked
for. What differs: ``__init__``, ``__eq__`` and ``__hash__`` are compiled together, the other
methods are closures over the fields, where ``dataclass`` compiles each method apart and
builds the class twice, which made the 27 classes every ``symbiont plan`` creates
(``language/``, ``planning/``, ``job.py``) half of its import time; no ``__doc__`` made from
the signature; no guard in ``__repr__`` against a value that contains itself (a frozen value
cannot); a class derives from ``object`` alone.
``tests/test_values.py`` checks each against ``dataclass``. The other packages use
``dataclasses``. The methods' templates are written out in ``symbiont._value_templates``
(``python -m symbiont.values`` writes it), so a process compiles none it finds there.
"""

from __future__ import annotations

import builtins
from types import FunctionType  # imported already by re and enum

from symbiont._value_templates import WRITTEN

TYPE_CHECKING = False  # not typing's, which ``symbiont --version`` need not import
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any, TypeVar, dataclass_transform

    T = TypeVar("T")
else:

    def dataclass_transform(**_: object) -> object:
        return lambda f: f


class _Missing:
    def __repr__(self) -> str:
        return "MISSING"


class _Factory:
    def __repr__(self) -> str:
        return "<factory>"


MISSING: Any = _Missing()
"""No default given (``dataclasses.MISSING`` stands for the same in a ``Field``)."""
_FACTORY = _Factory()
"""An ``__init__`` parameter's default where the field has a default factory."""


class Field:
    """What ``field(...)`` says of one field; ``name`` is set by ``@frozen``."""

    __slots__ = ("name", "annotation", "default", "default_factory", "init", "repr", "compare")

    def __init__(
        self,
        default: Any,
        default_factory: Callable[[], Any] | Any,
        init: bool,
        repr: bool,  # noqa: A002 -- dataclasses.field's name
        compare: bool,
    ) -> None:
        if default is not MISSING and default_factory is not MISSING:
            raise ValueError("cannot specify both default and default_factory")
        self.name = ""
        self.annotation = ""
        self.default = default
        self.default_factory = default_factory
        self.init = init
        self.repr = repr
        self.compare = compare


def field(
    *,
    default: Any = MISSING,
    default_factory: Any = MISSING,
    init: bool = True,
    repr: bool = True,  # noqa: A002 -- dataclasses.field's name
    compare: bool = True,
) -> Any:
    """``dataclasses.field`` for a ``@frozen`` class (no ``hash``, ``metadata``, ``kw_only``)."""
    return Field(default, default_factory, init, repr, compare)


@dataclass_transform(frozen_default=True, eq_default=True, field_specifiers=(field, Field))
def frozen(cls: type[T] | None = None, /, *, eq: bool = True) -> Any:
    """``@dataclass(frozen=True, slots=True)``, or with ``eq=False`` its ``eq=False``."""

    def wrap(cls: type[T]) -> type[T]:
        return _make(cls, eq)

    return wrap if cls is None else wrap(cls)


def replace(obj: T, /, **changes: Any) -> T:
    """``dataclasses.replace`` for a ``@frozen`` value, without importing ``dataclasses``."""
    for f in type(obj).__value_fields__:  # type: ignore[attr-defined]
        if not f.init:
            if f.name in changes:
                raise ValueError(
                    f"field {f.name} is declared with init=False, it cannot be specified with"
                    " replace()"
                )
            continue
        if f.name not in changes:
            changes[f.name] = getattr(obj, f.name)
    return obj.__class__(**changes)


def _fields_of(cls: type) -> list[Field]:
    out: list[Field] = []
    seen_default = False
    for name, annotation in cls.__dict__.get("__annotations__", {}).items():
        text = annotation if isinstance(annotation, str) else repr(annotation)
        if text.split("[")[0].rsplit(".", 1)[-1] in ("ClassVar", "InitVar", "KW_ONLY"):
            raise TypeError(f"{cls.__qualname__}.{name}: @frozen has no {text}")
        given = cls.__dict__.get(name, MISSING)
        f = given if isinstance(given, Field) else Field(given, MISSING, True, True, True)
        f.name, f.annotation = name, text
        if f.default is not MISSING and type(f.default).__hash__ is None:
            raise ValueError(
                f"mutable default {type(f.default)} for field {name} is not allowed:"
                " use default_factory"
            )
        if f.init:
            has_default = f.default is not MISSING or f.default_factory is not MISSING
            if seen_default and not has_default:
                raise TypeError(f"non-default argument {name!r} follows default argument")
            seen_default = seen_default or has_default
        out.append(f)
    return out


def _source(fields: list[Field], post_init: bool, eq: bool, hash_: bool) -> dict[str, str]:
    """The compiled methods' sources: ``__init__``, ``__eq__`` and ``__hash__`` as
    ``dataclass`` writes them, which every plan calls most (the others are closures).

    Field ``k`` is written ``_fk_`` and defaults are not written: the methods of one shape
    share one compiled template, renamed and given their defaults by ``_compiled``."""
    params, body = ["self"], []
    for k, f in enumerate(fields):
        name = f"_f{k}_"
        value = f"_dflt_{k}"
        if f.init:
            params.append(name)
            value = name
            if f.default_factory is not MISSING:
                value = f"_factory_{k}() if {name} is _FACTORY else {name}"
        elif f.default_factory is not MISSING:
            value = f"_factory_{k}()"
        elif f.default is MISSING:
            continue  # set by __post_init__, as dataclass leaves it
        body.append(f"  _set(self, {name!r}, {value})")
    if post_init:
        body.append("  self.__post_init__()")
    out = {"__init__": "\n".join([f"def __init__({', '.join(params)}):", *(body or ["  pass"])])}
    mine = "".join(f"self._f{k}_," for k, f in enumerate(fields) if f.compare)
    if eq:
        theirs = "".join(f"other._f{k}_," for k, f in enumerate(fields) if f.compare)
        out["__eq__"] = (
            "def __eq__(self, other):\n  if other.__class__ is self.__class__:\n"
            f"    return ({mine}) == ({theirs})\n  return NotImplemented"
        )
    if hash_:
        out["__hash__"] = f"def __hash__(self):\n  return hash(({mine}))"
    return out


_TEMPLATES: dict[tuple[object, ...], dict[str, str]] = {}
"""A shape of fields -> the sources of its methods."""
_SOURCES: dict[str, Any] = {}
"""A method's source -> its code, compiled once per process: of the 30-odd classes a
``symbiont plan`` makes, most share the shape of a method with another, and compiling is most
of what a class costs to make (start-up, issue 9)."""


def _compiled(
    made_cls: type, fields: list[Field], shape: tuple[bool, bool, bool], scope: dict[str, Any]
) -> dict[str, Any]:
    """The methods of ``_source(fields, *shape)`` for ``fields``: each template's code with
    each ``_fk_`` renamed to field ``k``'s name, over ``scope``, ``__init__`` with the fields'
    defaults. An ``__eq__`` or ``__hash__`` not compiled yet is compiled when first called
    (a plan compares and hashes three of its 30-odd value classes: start-up, issue 9)."""
    key = (
        tuple(
            (f.init, f.default_factory is MISSING, f.default is MISSING, f.compare) for f in fields
        ),
        *shape,
    )
    sources = _TEMPLATES.get(key)
    if sources is None:
        sources = _TEMPLATES[key] = _source(fields, *shape)
        shape_name = shape_key(key)
        for name, source in sources.items():  # compiled with the module, if written there
            code = WRITTEN.get(f"{shape_name}/{name}")
            if code is not None:
                _SOURCES.setdefault(source, code)
    get = {f"_f{k}_": f.name for k, f in enumerate(fields)}.get
    defaults = tuple(
        _FACTORY if f.default_factory is not MISSING else f.default
        for f in fields
        if f.init and (f.default is not MISSING or f.default_factory is not MISSING)
    )
    out = {}
    for name, source in sources.items():
        if name == "__init__" or source in _SOURCES:
            out[name] = _function(name, source, get, scope, defaults)
        else:
            out[name] = _when_called(made_cls, name, source, get, scope)
    return out


def shape_key(key: tuple[object, ...]) -> str:
    """A shape of fields (``_compiled``'s key) as the name ``_value_templates`` writes it:
    per field its init, no-factory, no-default and compare flags, then post-init, eq, hash."""
    fields, post_init, eq, hash_ = key
    bits = ["".join("1" if flag else "0" for flag in f) for f in fields]  # type: ignore[attr-defined]
    return ".".join(bits) + "/" + "".join("1" if b else "0" for b in (post_init, eq, hash_))


def _function(
    name: str, source: str, get: Callable[[str, str], str], scope: dict[str, Any], defaults: Any
) -> Any:
    """The method ``name`` of the template ``source``, its ``_fk_`` renamed by ``get``."""
    code = _SOURCES.get(source)
    if code is None:
        made: dict[str, Any] = {}
        exec(source, made)  # noqa: S102 -- the methods dataclass would compile
        code = _SOURCES[source] = made[name].__code__
    code = code.replace(
        co_varnames=tuple([get(n, n) for n in code.co_varnames]),
        co_names=tuple([get(n, n) for n in code.co_names]),
        co_consts=tuple([get(n, n) if type(n) is str else n for n in code.co_consts]),
    )
    return FunctionType(code, scope, name, defaults if name == "__init__" else None)


def _when_called(
    made_cls: type, name: str, source: str, get: Callable[[str, str], str], scope: dict[str, Any]
) -> Callable[..., Any]:
    """A stand-in for method ``name`` of ``made_cls`` that makes it, puts it in its place and
    calls it, the first time it is called."""

    def first_call(self: object, *args: object) -> Any:
        method = _function(name, source, get, scope, None)
        method.__qualname__ = first_call.__qualname__
        type.__setattr__(made_cls, name, method)
        return method(self, *args)

    return first_call


def _methods(cls: type, fields: list[Field]) -> dict[str, Callable[..., Any]]:
    """The other methods ``dataclass`` would add to ``cls`` (the made class): closures over
    its fields, not compiled, for what compiling costs at start-up."""
    own = cls.__dict__
    names = tuple(f.name for f in fields)
    name_set = frozenset(names)
    out: dict[str, Callable[..., Any]] = {}
    if "__repr__" not in own:
        shown = tuple(f.name for f in fields if f.repr)

        def __repr__(self: object) -> str:
            inner = ", ".join(f"{n}={getattr(self, n)!r}" for n in shown)
            return f"{self.__class__.__qualname__}({inner})"

        out["__repr__"] = __repr__
    if "__setattr__" in own or "__delattr__" in own:
        raise TypeError(f"cannot overwrite attribute __setattr__ in class {cls.__name__}")

    def __setattr__(self: Any, name: str, value: object) -> None:
        if type(self) is cls or name in name_set:
            raise _frozen_error(name)
        object.__setattr__(self, name, value)  # super(cls, self): cls's base is object

    def __delattr__(self: Any, name: str) -> None:
        if type(self) is cls or name in name_set:
            raise _frozen_error(name)
        object.__delattr__(self, name)

    def __getstate__(self: object) -> list[Any]:
        return [getattr(self, n) for n in names]

    def __setstate__(self: object, state: list[Any]) -> None:
        for name, value in zip(names, state, strict=False):
            object.__setattr__(self, name, value)

    out |= {"__setattr__": __setattr__, "__delattr__": __delattr__}
    state: dict[str, Callable[..., Any]] = {
        "__getstate__": __getstate__,
        "__setstate__": __setstate__,
    }
    return out | {k: v for k, v in state.items() if k not in own}  # as dataclass keeps its own


def _frozen_error(name: str) -> Exception:
    from dataclasses import FrozenInstanceError

    return FrozenInstanceError(f"cannot assign to field {name!r}")


class _LazyDataclassFields:
    """``__dataclass_fields__``: ``dataclasses.Field`` objects, made when first asked for."""

    def __get__(self, instance: object, owner: type) -> dict[str, Any]:
        import dataclasses

        made: dict[str, Any] = {}
        for f in owner.__dict__["__value_fields__"]:
            df: Any = dataclasses.field(
                default=dataclasses.MISSING if f.default is MISSING else f.default,
                default_factory=(
                    dataclasses.MISSING if f.default_factory is MISSING else f.default_factory
                ),
                init=f.init,
                repr=f.repr,
                compare=f.compare,
            )
            df.name, df.type, df.kw_only = f.name, f.annotation, False
            df._field_type = dataclasses._FIELD  # type: ignore[attr-defined]
            made[f.name] = df
        type.__setattr__(owner, "__dataclass_fields__", made)
        return made


def _make(cls: type[T], eq: bool) -> type[T]:
    if cls.__bases__ != (object,):  # a base's fields, or its own __setattr__: use dataclass
        raise TypeError(f"{cls.__qualname__}: a @frozen class derives from object alone")
    fields = _fields_of(cls)
    names = tuple(f.name for f in fields)
    namespace = {k: v for k, v in cls.__dict__.items() if k not in names and k not in _NOT_COPIED}
    namespace["__slots__"] = names
    namespace["__match_args__"] = namespace.get(
        "__match_args__", tuple(f.name for f in fields if f.init)
    )
    namespace["__value_fields__"] = tuple(fields)
    namespace["__dataclass_fields__"] = _LazyDataclassFields()
    metaclass: Any = type(cls)
    made_cls = metaclass(cls.__name__, cls.__bases__, namespace)
    made_cls.__qualname__ = cls.__qualname__
    methods = _methods(made_cls, fields)
    own = cls.__dict__
    explicit_hash = "__hash__" in own and not (own["__hash__"] is None and "__eq__" in own)
    wanted = {
        "__init__": "__init__" not in own,
        "__eq__": eq and "__eq__" not in own,
        "__hash__": eq and not explicit_hash,  # dataclass's table, for frozen=True
    }
    scope: dict[str, Any] = {
        "__builtins__": builtins,
        "_set": object.__setattr__,
        "_FACTORY": _FACTORY,
    }
    for k, f in enumerate(fields):
        scope[f"_dflt_{k}"] = f.default
        scope[f"_factory_{k}"] = f.default_factory
    shape = ("__post_init__" in own, wanted["__eq__"], wanted["__hash__"])
    scope |= _compiled(made_cls, fields, shape, scope)
    annotations = {f.name: f.annotation for f in fields if f.init}
    scope["__init__"].__annotations__ = {**annotations, "return": None}  # inspect.signature's
    methods |= {name: scope[name] for name, want in wanted.items() if want}
    for name, method in methods.items():
        method.__qualname__ = f"{cls.__qualname__}.{name}"
        setattr(made_cls, name, method)
    return made_cls


_NOT_COPIED = ("__dict__", "__weakref__")


def _write_templates(path: str) -> None:
    """Write ``symbiont/_value_templates.py``: the templates of the value classes' shapes
    (``python -m symbiont.values``, after a change of ``_source`` or a new shape)."""
    import importlib

    for module in _FROZEN_MODULES:
        importlib.import_module(module)
    with open(path, encoding="utf-8") as f:
        head = f.read().split("\nWRITTEN = {}\n")[0]
    out = [head, "WRITTEN = {}\n"]
    for key in sorted(_TEMPLATES, key=shape_key):
        for method, source in _TEMPLATES[key].items():
            named = f"{shape_key(key)}/{method}"
            body = source.replace("\n  ", "\n    ")
            out.append(f"{body}\nWRITTEN[{named!r}] = {method}.__code__\n")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out))


_FROZEN_MODULES = (
    "symbiont.limits", "symbiont.job", "symbiont.language.terms", "symbiont.language.parser",
    "symbiont.planning.universe", "symbiont.planning.best_first", "symbiont.planning.symmetry",
    "symbiont.planning.selection", "symbiont.planning.problem", "symbiont.planning.task_tree",
    "symbiont.planning.steps", "symbiont.planning.emt", "symbiont.planning.heuristics",
    "symbiont.planning.grounding", "symbiont.planning.ground_task",
)  # fmt: skip
"""The modules whose classes are ``@frozen`` (``grep -l @frozen``)."""

if __name__ == "__main__":  # this file run is not the module the classes are made by
    import symbiont._value_templates
    import symbiont.values

    symbiont.values._write_templates(symbiont._value_templates.__file__)
