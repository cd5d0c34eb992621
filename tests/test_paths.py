"""``symbiont.paths`` spells and tests paths as ``pathlib`` does (checked against it)."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from symbiont.paths import as_path, file_path, is_dir, is_file, joined, parent

PATHS = st.lists(st.sampled_from(["", "/", "//", "///", ".", "..", "a", "b.txt", "./", " c"]),
                 max_size=6).map("".join)  # fmt: skip
EDGES = ["", ".", "/", "//", "///", "//a//b/", "a/./b/", "./a", "a/..", "..", "/./", "a//"]


@given(PATHS)
def test_a_path_is_spelled_as_pathlib_spells_it(text: str) -> None:
    assert file_path(text) == str(Path(text))
    assert parent(file_path(text)) == str(Path(text).parent)


@given(PATHS, PATHS)
def test_a_name_in_a_folder_is_spelled_as_pathlib_joins_it(folder: str, name: str) -> None:
    assert joined(file_path(folder), name) == str(Path(folder) / name)


def test_the_edges() -> None:
    for text in EDGES:
        assert (file_path(text), parent(text)) == (str(Path(text)), str(Path(text).parent))
        for name in EDGES:
            assert joined(text, name) == str(Path(text) / name), (text, name)
    assert as_path("a//b/") == Path("a/b")


def test_files_and_folders_as_pathlib_tells_them(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    os.symlink(tmp_path / "missing", tmp_path / "broken")
    os.symlink(tmp_path / "file", tmp_path / "link")
    for name in ("file", "link", "broken", "missing", "file/below", "", "bad\0name"):
        path = str(tmp_path / name) if "\0" not in name else name
        assert (is_file(path), is_dir(path)) == (Path(path).is_file(), Path(path).is_dir()), name
