"""``@frozen`` makes what ``@dataclass(frozen=True, slots=True)`` makes (``symbiont.values``):
each shape of class the package uses, made both ways from one class body, behaves alike."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import pickle
from collections.abc import Callable
from typing import Any

import pytest

from symbiont import values


def _plain(deco: Callable[..., Any], fld: Callable[..., Any]) -> type:
    @deco
    class Plain:
        """Two fields."""

        a: int
        b: str

    return Plain


def _defaults(deco: Callable[..., Any], fld: Callable[..., Any]) -> type:
    @deco
    class Defaults:
        """Every kind of default, a hidden field and one that does not compare."""

        a: int
        b: str = "b"
        c: dict[str, int] = fld(default_factory=dict)
        d: int = fld(default=4, compare=False)
        e: int = fld(default=0, init=False, repr=False, compare=False)
        f: int = fld(init=False, repr=False, compare=False)

        def __post_init__(self) -> None:
            object.__setattr__(self, "f", self.a * 2)

    return Defaults


def _own_hash(deco: Callable[..., Any], fld: Callable[..., Any]) -> type:
    @deco
    class OwnHash:
        name: str
        spelling: str = fld(default="", compare=False)

        def __hash__(self) -> int:
            return hash(self.name) ^ 7

    return OwnHash


def _own_eq(deco: Callable[..., Any], fld: Callable[..., Any]) -> type:
    @deco
    class OwnEq:
        name: str
        args: tuple[str, ...] = ()

        def __eq__(self, other: object) -> bool:
            return isinstance(other, OwnEq) and other.name.lower() == self.name.lower()

        def __hash__(self) -> int:
            return hash(self.name.lower())

    return OwnEq


def _empty(deco: Callable[..., Any], fld: Callable[..., Any]) -> type:
    @deco
    class Empty:
        pass

    return Empty


SHAPES = {
    "plain": (_plain, True, [(1, "x"), (1, "y"), (2, "x")]),
    "defaults": (_defaults, True, [(1,), (1, "z"), (2, "b", {"k": 1}), (1, "b", {}, 9)]),
    "own hash": (_own_hash, True, [("x",), ("x", "X"), ("y",)]),
    "own eq, eq=False": (_own_eq, False, [("Ab",), ("ab", ("x",)), ("c",)]),
    "empty": (_empty, True, [()]),
}


def _both(shape: str) -> tuple[type, type, list[tuple[Any, ...]]]:
    make, eq, args = SHAPES[shape]
    ours = make(values.frozen if eq else values.frozen(eq=False), values.field)
    theirs = make(dataclasses.dataclass(frozen=True, slots=True, eq=eq), dataclasses.field)
    return ours, theirs, args


def _state(obj: object) -> list[Any]:
    return [getattr(obj, f.name, "<unset>") for f in dataclasses.fields(obj)]  # type: ignore[arg-type]


def _outcome(f: Callable[[Any], Any], x: object) -> tuple[str, Any]:
    try:
        return ("value", f(x))
    except Exception as e:  # noqa: BLE001 -- the outcome compared
        return ("raises", type(e))


@pytest.mark.parametrize("shape", SHAPES)
def test_a_value_class_behaves_as_its_dataclass(shape: str) -> None:
    ours, theirs, arguments = _both(shape)
    assert str(inspect.signature(ours)) == str(inspect.signature(theirs))
    assert ours.__slots__ == theirs.__slots__  # type: ignore[attr-defined]
    assert ours.__match_args__ == theirs.__match_args__  # type: ignore[attr-defined]
    assert dataclasses.is_dataclass(ours)
    for f, g in zip(dataclasses.fields(ours), dataclasses.fields(theirs), strict=True):
        assert (f.name, f.type, f.init, f.repr, f.compare, f.hash, f.default, f.kw_only) == (
            g.name, g.type, g.init, g.repr, g.compare, g.hash, g.default, g.kw_only
        )  # fmt: skip
        assert f.default_factory == g.default_factory
    made = [(ours(*a), theirs(*a)) for a in arguments]
    for x, y in made:
        assert repr(x).split("(", 1)[1] == repr(y).split("(", 1)[1]
        assert _state(x) == _state(y)
        assert dataclasses.asdict(x) == dataclasses.asdict(y)  # type: ignore[call-overload]
        assert _outcome(hash, x) == _outcome(hash, y)
        for name in ours.__slots__:  # type: ignore[attr-defined]
            with pytest.raises(dataclasses.FrozenInstanceError) as ours_error:
                setattr(x, name, 1)
            with pytest.raises(dataclasses.FrozenInstanceError) as their_error:
                setattr(y, name, 1)
            assert str(ours_error.value) == str(their_error.value)
            with pytest.raises(dataclasses.FrozenInstanceError):
                delattr(x, name)
        # another name: Python 3.11's slots dataclass raises TypeError (its __setattr__ names
        # the class it replaced), a value the FrozenInstanceError it means
        with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'z'"):
            x.z = 1  # type: ignore[attr-defined]
        for again in (copy.copy(x), copy.deepcopy(x)):  # as pickle does (local classes do not)
            assert type(again) is ours and _state(again) == _state(x) and again == x
        init = [f.name for f in dataclasses.fields(ours) if f.init]
        for replace in (dataclasses.replace, values.replace):
            changed = replace(x, **{init[0]: getattr(x, init[0])}) if init else replace(x)
            assert type(changed) is ours and changed == x and _state(changed) == _state(x)
        hidden = [f.name for f in dataclasses.fields(ours) if not f.init]
        for name in hidden:
            with pytest.raises(ValueError, match=f"field {name} is declared with init=False"):
                values.replace(x, **{name: 1})
    for x1, y1 in made:  # equality between instances, and against another type
        for x2, y2 in made:
            assert (x1 == x2) == (y1 == y2) and (x1 != x2) == (y1 != y2)
        assert (x1 == object()) is False and (y1 == object()) is False


def test_what_dataclass_refuses_value_refuses() -> None:
    with pytest.raises(TypeError, match="non-default argument 'b' follows default argument"):

        @values.frozen
        class Order:
            a: int = 0
            b: int

    with pytest.raises(TypeError, match="derives from object alone"):

        @values.frozen
        class Derived(Exception):
            a: int

    with pytest.raises(ValueError, match="mutable default"):

        @values.frozen
        class Mutable:
            a: list[int] = []  # noqa: RUF012


def test_the_package_value_classes_pickle_and_replace() -> None:
    from symbiont.language.terms import Condition, Variable
    from symbiont.planning.problem import Limits

    c = Condition("At", ("Robot", Variable("x")))
    for v in (c, Limits(), Variable("y", "PART")):
        assert pickle.loads(pickle.dumps(v)) == v and hash(copy.deepcopy(v)) == hash(v)
        assert dataclasses.replace(v) == v


def test_each_written_method_is_the_code_of_its_template() -> None:
    """``symbiont._value_templates`` holds, for each shape it names, the code that compiling
    ``values._source`` gives (start-up, issue 9)."""
    from symbiont._value_templates import WRITTEN

    assert WRITTEN
    for name, written in WRITTEN.items():
        field_bits, flags, method = name.split("/")
        fields = []
        for bits in field_bits.split(".") if field_bits else []:
            init, no_factory, no_default, compare = (b == "1" for b in bits)
            fields.append(
                values.Field(
                    values.MISSING if no_default else 0,
                    values.MISSING if no_factory else list,
                    init,
                    True,
                    compare,
                )
            )
        post_init, eq, hash_ = (b == "1" for b in flags)
        made: dict[str, Any] = {}
        exec(values._source(fields, post_init, eq, hash_)[method], made)  # noqa: S102
        code = made[method].__code__
        for attribute in ("co_code", "co_names", "co_varnames", "co_consts", "co_argcount"):
            assert getattr(written, attribute) == getattr(code, attribute), (name, attribute)


def test_symbiont_plan_compiles_no_method_of_a_value_class() -> None:
    """Every method ``plan`` makes is one written in ``symbiont._value_templates``."""
    import subprocess
    import sys

    from conftest import REPO

    probe = (
        "import contextlib, io\nfrom symbiont.interface.cli import main\n"
        "from symbiont import values, _value_templates as t\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['plan', 'examples/cranfield', '--planner', 'search']) == 0\n"
        "written = {id(c) for c in t.WRITTEN.values()}\n"
        "print(sum(id(c) not in written for c in values._SOURCES.values()))"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == "0\n", "a new shape of value class: python -m symbiont.values writes it"
