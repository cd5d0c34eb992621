"""Where the named places of the cell are, and how wide its objects are (3.2.1).

The report's ``At(Hand,*loc)`` is verified by comparing the position sensor's reading with
"*loc": the Monitor needs the pose of every location a plan may name. A pose is the
end-effector's (x, y, z, roll, pitch, yaw): lengths in the job's unit (the Cranfield job uses
cm), angles in degrees.

The plans name more places than any table lists -- 2.3.7's partial instantiation builds
``Lever:Hover_pos`` and ``Casing_1_center_hole>Hover_pos`` from the rules. The pose of a name
is therefore derived, deterministically, by this rule:

1. a name listed in the locations table has the pose written there;
2. otherwise a name ``BASE:SUFFIX`` or ``BASE>SUFFIX`` (the last ``:`` or ``>`` splits it;
   both sides non-empty) has the pose of ``BASE`` -- itself found by this rule -- plus the
   offset of ``SUFFIX``: the offsets table's entry for it, else the default offset
   (10 up, ``(0, 0, 10, 0, 0, 0)``, unless the file says otherwise); poses add componentwise;
3. any other name has a stable pose from a hash of its text (BLAKE2b of its UTF-8 bytes):
   x and y in [-50, 50), z in [0, 25), rounded to 0.01, orientation (0, 0, 0). The same name
   gets the same pose in every process (unlike Python's ``hash``), so the simulated sensors
   and the Monitor always agree; distinct unknown names almost never coincide.

Widths are per object, with one default for objects the table does not list: what a
``width(*object)`` expectation or simulation rule means.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

Pose = tuple[float, float, float, float, float, float]
"""(x, y, z, roll, pitch, yaw): a position and three orientation angles in degrees."""

SEPARATORS = (":", ">")
"""What joins a base name to a suffix in 2.3.7's partially instantiated names."""
DEFAULT_OFFSET: Pose = (0.0, 0.0, 10.0, 0.0, 0.0, 0.0)
DEFAULT_WIDTH = 2.0
HASHED_AREA = ((-50.0, 50.0), (-50.0, 50.0), (0.0, 25.0))
"""Where rule 3 puts a name nothing else places: ranges of x, y and z."""


def as_pose(values: object) -> Pose | None:
    """``values`` as a pose: six finite numbers (not booleans), else ``None``."""
    if not isinstance(values, list | tuple) or len(values) != 6:
        return None
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            return None
        out.append(float(v))
    return (out[0], out[1], out[2], out[3], out[4], out[5])


def add_poses(a: Pose, b: Pose) -> Pose:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5])


def hashed_pose(name: str) -> Pose:
    """Rule 3: a stable pose for a name nothing else places."""
    digest = hashlib.blake2b(name.encode("utf-8"), digest_size=6).digest()
    coords = []
    for k, (lo, hi) in enumerate(HASHED_AREA):
        fraction = int.from_bytes(digest[2 * k : 2 * k + 2], "big") / 65536
        coords.append(round(lo + fraction * (hi - lo), 2))
    return (coords[0], coords[1], coords[2], 0.0, 0.0, 0.0)


def split_derived(name: str) -> tuple[str, str] | None:
    """``(BASE, SUFFIX)`` of ``BASE:SUFFIX`` or ``BASE>SUFFIX`` (the last separator)."""
    cut = max(name.rfind(s) for s in SEPARATORS)
    if 0 < cut < len(name) - 1:
        return name[:cut], name[cut + 1 :]
    return None


@dataclass(frozen=True, slots=True)
class Geometry:
    """The locations table, the offsets of derived names, and the widths of objects."""

    locations: Mapping[str, Pose] = field(default_factory=dict, hash=False)
    offsets: Mapping[str, Pose] = field(default_factory=dict, hash=False)
    """Suffix -> offset added to the base's pose (rule 2)."""
    default_offset: Pose = DEFAULT_OFFSET
    widths: Mapping[str, float] = field(default_factory=dict, hash=False)
    default_width: float = DEFAULT_WIDTH

    def __post_init__(self) -> None:
        for name in ("locations", "offsets", "widths"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    def pose(self, name: str) -> Pose:
        """The pose of a location (or object) name, by the rule of the module docstring."""
        pose = self.locations.get(name)
        if pose is not None:
            return pose
        parts = split_derived(name)
        if parts is None:
            return hashed_pose(name)
        base, suffix = parts
        return add_poses(self.pose(base), self.offsets.get(suffix, self.default_offset))

    def derivation(self, name: str) -> str:
        """How the pose of ``name`` is found, in a phrase (for ``symbiont check``)."""
        if name in self.locations:
            return "the locations table"
        parts = split_derived(name)
        if parts is None:
            return "a hash of the name"
        base, suffix = parts
        how = f"the {suffix} offset" if suffix in self.offsets else "the default offset"
        return f"the pose of {base} ({self.derivation(base)}) plus {how}"

    def width(self, name: str) -> float:
        """The width of an object: the widths table's, else the default."""
        return self.widths.get(name, self.default_width)
