"""A copy of the Cranfield job with one text of one of its files replaced: the bad input of
the tests of issue 15."""

from __future__ import annotations

import shutil
from pathlib import Path

CRANFIELD = Path(__file__).resolve().parents[2] / "examples" / "cranfield"


def edited_cranfield(tmp_path: Path, file: str, old: str, new: str) -> Path:
    """``examples/cranfield`` copied to ``tmp_path/job``, the first ``old`` of ``file``
    replaced by ``new`` (which must be there)."""
    job = tmp_path / "job"
    shutil.copytree(CRANFIELD, job)
    path = job / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return job
