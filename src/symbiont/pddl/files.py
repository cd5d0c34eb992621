"""Writing PDDL exports and imported jobs to folders, and reading an export's names back.

An export folder holds ``domain.pddl``, ``problem.pddl`` and ``names.json`` (``ExportNames``);
an imported job folder holds ``rules.txt``, ``state.txt``, ``types.txt`` (when the PDDL is
typed) and ``job.toml`` (``symbiont.job``), the rules laid out as in Appendix A.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from symbiont.language.lexer import Source
from symbiont.language.terms import Condition, Operator
from symbiont.pddl.errors import PddlError
from symbiont.pddl.export import ExportNames, PddlExport

if TYPE_CHECKING:
    from symbiont.pddl.importer import ImportedJob

DOMAIN_FILE = "domain.pddl"
PROBLEM_FILE = "problem.pddl"
NAMES_FILE = "names.json"


def write_pddl(export: PddlExport, outdir: Path) -> tuple[Path, Path, Path]:
    """Write ``domain.pddl``, ``problem.pddl`` and ``names.json`` into ``outdir``."""
    outdir.mkdir(parents=True, exist_ok=True)
    paths = (outdir / DOMAIN_FILE, outdir / PROBLEM_FILE, outdir / NAMES_FILE)
    names = json.dumps(export.names.to_json(), indent=1) + "\n"
    for path, text in zip(paths, (export.domain_text, export.problem_text, names), strict=True):
        path.write_text(text, encoding="utf-8")
    return paths


def read_names(path: Path) -> ExportNames:
    """The names of an export, from its ``names.json``."""
    source = Source.read(path, PddlError)
    try:
        return ExportNames.from_json(json.loads(source.text))
    except json.JSONDecodeError as e:
        raise PddlError(source.name, e.lineno, e.colno, f"expected JSON: {e.msg}") from None
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise PddlError(source.name, 1, 1, f"expected the names of an export: {e}") from None


def write_job(job: ImportedJob, outdir: Path) -> Path:
    """Write the imported job's files and its ``job.toml`` into ``outdir``; return ``outdir``."""
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / "rules.txt").write_text(rules_text(job.rules), encoding="utf-8")
    (outdir / "state.txt").write_text("".join(f"{c}\n" for c in job.state), encoding="utf-8")
    toml = [
        f"# Imported from PDDL: {job.domain_file}, {job.problem_file} (symbiont import-pddl)",
        f"name = {_toml_string(job.name)}",
        'rules = "rules.txt"',
        'state = "state.txt"',
        f"goal = {_toml_string(str(job.goal))}",
    ]
    if job.types:
        width = max(len(o) for o, _ in job.types)
        types = "".join(f"{o:<{width}} {t}\n" for o, t in job.types)
        (outdir / "types.txt").write_text(types, encoding="utf-8")
        toml.append('types = "types.txt"')
    (outdir / "job.toml").write_text("\n".join(toml) + "\n", encoding="utf-8")
    return outdir


def rules_text(rules: tuple[Operator, ...]) -> str:
    """Operator rules in the layout of Appendix A: one condition a line, each list ended."""

    def block(keyword: str, conditions: tuple[Condition, ...]) -> list[str]:
        return [f"    {keyword}", *(f"        {c}" for c in conditions), "        END"]

    out: list[str] = []
    for op in rules:
        out += [str(op.header), *block("PRECONDITIONS:", op.preconditions)]
        out += [*block("DELETE_LIST:", op.delete_list), *block("ADD_LIST:", op.add_list), ""]
    return "\n".join(out)


def _toml_string(text: str) -> str:
    return json.dumps(text)  # a TOML basic string: the same escapes as JSON's, for ASCII
