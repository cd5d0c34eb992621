"""The interface layer's shape: ``cli`` puts the commands together and nothing imports it;
the terminal and the web page are two Presenter/Interpreters that do not know each other."""

from __future__ import annotations

import ast
from pathlib import Path

import symbiont.interface

INTERFACE = Path(symbiont.interface.__file__).parent


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


def test_no_module_imports_the_cli() -> None:
    importers = [
        p.relative_to(INTERFACE).as_posix()
        for p in sorted(INTERFACE.rglob("*.py"))
        if p.name != "cli.py" and "symbiont.interface.cli" in _imports(p)
    ]
    assert importers == []


def test_the_terminal_and_the_web_do_not_know_each_other() -> None:
    terminal = {INTERFACE / "terminal.py", INTERFACE / "decide.py"}
    web = set((INTERFACE / "web").rglob("*.py"))
    for p in terminal:
        assert not any(m.startswith("symbiont.interface.web") for m in _imports(p)), p
    for p in web:
        imported = _imports(p)
        assert not {"symbiont.interface.terminal", "symbiont.interface.decide"} & imported, p
