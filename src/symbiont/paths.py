"""File paths as text, spelled as ``pathlib`` spells them, without importing ``pathlib``.

``symbiont plan`` reads a job folder's files and names them in its error places
(``FILE:LINE:COL: ...``) as ``str(pathlib.Path(...))`` prints them; ``pathlib`` itself, with
the ``urllib.parse``, ``ipaddress``, ``fnmatch`` and ``ntpath`` it imports, was a tenth of the
command's start-up (issue 9). ``JobInputs`` therefore holds its paths as this text, and the
commands that need a ``Path`` (run, resume, serve, capabilities...) make one from it.

On POSIX the spelling is computed here, as ``PurePosixPath`` does it: the root kept (two
leading slashes stay two, three or more become one), empty and ``.`` parts dropped, ``.``
for nothing left. Elsewhere ``pathlib`` is imported and asked.
"""

from __future__ import annotations

import errno
import os
import stat

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from pathlib import Path

_POSIX = os.name == "posix"
_IGNORED = (errno.ENOENT, errno.ENOTDIR, errno.EBADF, errno.ELOOP)
"""The errors ``Path.is_file`` and ``Path.is_dir`` read as "no" (pathlib's ``_IGNORED_ERRNOS``)."""


def _split(text: str) -> tuple[str, list[str]]:
    """The root (``""``, ``/`` or ``//``) and the parts of a POSIX path."""
    root = ""
    if text.startswith("/"):
        rest = text.lstrip("/")
        root = "//" if len(text) - len(rest) == 2 else "/"
        text = rest
    return root, [part for part in text.split("/") if part and part != "."]


def file_path(text: str) -> str:
    """``str(Path(text))``: the command line's and job.toml's path, as pathlib prints it."""
    if not _POSIX:
        from pathlib import Path

        return str(Path(text))
    root, parts = _split(text)
    return root + "/".join(parts) or "."


def joined(folder: str, name: str) -> str:
    """``str(Path(folder) / name)``: ``name`` in ``folder``, or ``name`` if it is absolute."""
    if not _POSIX:
        from pathlib import Path

        return str(Path(folder) / name)
    if name.startswith("/"):
        return file_path(name)
    root, parts = _split(folder)
    return root + "/".join(parts + _split(name)[1]) or "."


def parent(path: str) -> str:
    """``str(Path(path).parent)``: the folder holding ``path`` (``.`` for a bare name)."""
    if not _POSIX:
        from pathlib import Path

        return str(Path(path).parent)
    root, parts = _split(path)
    return root + "/".join(parts[:-1]) or "."


def _is(path: str, kind: int) -> bool:
    """``Path(path).is_dir()`` (``kind`` ``S_IFDIR``) or ``.is_file()`` (``S_IFREG``), with
    the same errors raised and the same read as "no"."""
    try:
        return stat.S_IFMT(os.stat(path).st_mode) == kind
    except OSError as e:
        if getattr(e, "errno", None) not in _IGNORED:
            raise
        return False
    except ValueError:  # not encodable, or a NUL in it
        return False


def is_dir(path: str) -> bool:
    """``Path(path).is_dir()``."""
    return _is(path, stat.S_IFDIR)


def is_file(path: str) -> bool:
    """``Path(path).is_file()``."""
    return _is(path, stat.S_IFREG)


def as_path(text: str) -> Path:
    """``Path(text)``, ``pathlib`` imported only when a command line gives such a path
    (``plan -o FILE``, ``validate PLANFILE``): argparse's ``type`` for them."""
    from pathlib import Path

    return Path(text)
