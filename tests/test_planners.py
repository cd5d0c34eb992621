"""The planner registry: every planner by its name, imported only when asked for, and no
upward import (``planning/`` never imports ``pddl/`` or the interface)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from symbiont.planners import PLANNERS


def _modules_after(code: str) -> set[str]:
    """The ``symbiont`` modules loaded by a fresh interpreter after running ``code``."""
    probe = (
        f"{code}\nimport sys\nprint('\\n'.join(m for m in sys.modules if m.startswith('symbiont')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=60
    ).stdout
    return set(out.split())


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_each_planner_is_registered_under_its_own_name(name: str) -> None:
    assert PLANNERS[name].name == name
    assert PLANNERS[name] is PLANNERS[name]  # made once


def test_an_unknown_name_is_not_a_planner() -> None:
    assert "nonesuch" not in PLANNERS
    assert PLANNERS.get("nonesuch") is None
    with pytest.raises(KeyError):
        PLANNERS["nonesuch"]


def test_naming_the_planners_imports_none_of_them() -> None:
    loaded = _modules_after("from symbiont.planners import PLANNERS; sorted(PLANNERS)")
    assert not {m for m in loaded if m.startswith(("symbiont.planning", "symbiont.pddl"))}


def test_a_planner_loads_only_its_own_modules() -> None:
    loaded = _modules_after("from symbiont.planners import PLANNERS; PLANNERS['goalstack']")
    assert "symbiont.planning.goalstack" in loaded
    assert not {m for m in loaded if m.startswith("symbiont.pddl")}
    assert "symbiont.planning.search" not in loaded


def test_the_planning_package_never_imports_pddl_or_the_interface() -> None:
    from pathlib import Path

    import symbiont.planning

    names = sorted(
        f"symbiont.planning.{p.stem}"
        for p in Path(symbiont.planning.__file__).parent.glob("*.py")
        if p.stem != "__init__"
    )
    loaded = _modules_after("\n".join(f"import {n}" for n in names))
    upward = {
        m for m in loaded if m.startswith(("symbiont.pddl", "symbiont.interface", "symbiont.bus"))
    }
    assert not upward
