"""A sensor adapter for Symbiont: what you copy to connect your own sensors (docs/adapters.md).

Standalone: only ``zenoh`` (``pip install eclipse-zenoh``) and the standard library, no
``import symbiont``. It plays the sensor suite S of the job's ``sensors.toml`` (3.2.1): it
keeps a simulated world -- the state the run starts from (``PlanRequested``), changed by the
EMT rows of every subtask completed (``PlanReady``, ``PlanRevised``, ``SubtaskCompleted``) and
by a dropped part (``FaultInjected`` ``drop``, from ``robot.py --drop-at``) -- and publishes a
``SensorReading`` of every sensor, read by the file's ``simulate`` rules, at its rate.
Replace ``read_sensors`` with your drivers.

    python examples/adapters/sensors.py examples/cranfield/sensors.toml \\
        --cell Cranfield_Benchmark_assembly --connect tcp/127.0.0.1:7447

with the run started as ``symbiont run examples/cranfield --approve --bus zenoh --external
robot,sensors``. Every sensor is read ``--rate`` times a second of job time, and whenever
the world changes. In virtual time (the run's default) the adapter answers the clock barrier
with its next frame due (``next``) and reads on ``@clock/advance``; on a real clock it reads
on the wall clock.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import queue
import random
import sys
import time
import tomllib
import uuid
from typing import Any

import zenoh

Reading = Any  # 0 or 1, a number, or a pose [x, y, z, roll, pitch, yaw]
WANTED = {"PlanRequested", "PlanReady", "PlanRevised", "SubtaskCompleted", "FaultInjected",
          "JobCompleted", "JobAborted"}  # fmt: skip
"""What changes the simulated world, or ends the job; other messages are only counted."""
ZERO = {"binary": 0, "scalar": 0.0, "pose": [0.0] * 6}


def parse(condition: str) -> tuple[str, tuple[str, ...]]:
    """``Name(a,b)`` as ``("Name", ("a", "b"))``; ``Handempty`` as ``("Handempty", ())``."""
    name, _, rest = condition.partition("(")
    return name.strip(), tuple(a.strip() for a in rest.rstrip(")").split(",")) if rest else ()


def match(pattern: str, condition: str) -> dict[str, str] | None:
    """Bindings of ``*var`` if ``condition`` matches ``pattern`` (``-`` matches anything)."""
    (pn, pargs), (cn, cargs) = parse(pattern), parse(condition)
    if pn != cn or len(pargs) != len(cargs):
        return None
    found: dict[str, str] = {}
    for p, c in zip(pargs, cargs, strict=True):
        if p.startswith("*"):
            if found.setdefault(p[1:], c) != c:
                return None
        elif p != "-" and p != c:
            return None
    return found


class Suite:
    """The sensors of ``sensors.toml`` and the geometry their readings refer to."""

    def __init__(self, path: str, rng: random.Random) -> None:
        with open(path, "rb") as f:
            data = tomllib.load(f)
        self.sensors: dict[str, dict[str, Any]] = data["sensors"]
        self.locations: dict[str, Any] = data.get("locations", {})
        derived = data.get("derived_poses", {})
        self.offsets: dict[str, list[float]] = derived.get("offsets", {})
        self.default_offset = derived.get("default_offset", [0.0, 0.0, 10.0, 0.0, 0.0, 0.0])
        objects = data.get("objects", {})
        self.widths: dict[str, float] = objects.get("widths", {})
        self.default_width = float(objects.get("default_width", 2.0))
        self.rng = rng
        self.last = {name: ZERO[s["kind"]] for name, s in self.sensors.items()}

    def pose(self, name: str) -> list[float]:
        """A location's pose: the table (aliases followed), BASE:SUFFIX / BASE>SUFFIX as
        BASE's pose plus the suffix's offset, else a stable pose from a hash of the name."""
        written = self.locations.get(name)
        if isinstance(written, str):
            return self.pose(written)
        if written is not None:
            return [float(v) for v in written]
        cut = max(name.rfind(":"), name.rfind(">"))
        if 0 < cut < len(name) - 1:
            offset = self.offsets.get(name[cut + 1 :], self.default_offset)
            return [a + float(b) for a, b in zip(self.pose(name[:cut]), offset, strict=True)]
        digest = hashlib.blake2b(name.encode("utf-8"), digest_size=6).digest()
        area = ((-50.0, 50.0), (-50.0, 50.0), (0.0, 25.0))
        xyz = [
            round(lo + int.from_bytes(digest[2 * k : 2 * k + 2], "big") / 65536 * (hi - lo), 2)
            for k, (lo, hi) in enumerate(area)
        ]
        return [*xyz, 0.0, 0.0, 0.0]

    def value(self, written: Any, kind: str, bindings: dict[str, str]) -> Reading | None:
        if isinstance(written, list):
            return [float(v) for v in written]
        if not isinstance(written, str):
            return int(written) if kind == "binary" else float(written)
        text = written.strip()
        for fn in ("width(", "pose("):
            if text.startswith(fn) and text.endswith(")"):
                arg = text[len(fn) : -1]
                name = bindings.get(arg[1:]) if arg.startswith("*") else arg
                if name is None:
                    return None
                return (
                    self.widths.get(name, self.default_width) if fn == "width(" else self.pose(name)
                )
        if text.startswith("*"):
            name = bindings.get(text[1:])
            return None if name is None else self.pose(name)
        return float(text)

    def read_sensors(self, world: set[str]) -> dict[str, Reading]:
        """One frame: each sensor by its simulate rule on the world, with its noise."""
        out = {}
        for name, s in self.sensors.items():
            rule, kind = s.get("simulate"), s["kind"]
            value = None
            if rule is not None:
                matches = sorted(c for c in world if match(rule["when"], c) is not None)
                if matches:
                    value = self.value(rule["value"], kind, match(rule["when"], matches[0]) or {})
                if value is None and "otherwise" in rule:
                    value = self.value(rule["otherwise"], kind, {})
            value = self.last[name] if value is None else value
            self.last[name] = value
            sigma = float(s.get("noise", 0.0))
            if sigma > 0 and kind == "pose":
                value = [v + self.rng.gauss(0.0, sigma) for v in value]
            elif sigma > 0:
                noisy = value + self.rng.gauss(0.0, sigma)
                value = int(noisy >= 0.5) if kind == "binary" else noisy
            out[name] = value
        return out


class Adapter:
    def __init__(self, args: argparse.Namespace) -> None:
        self.suite = Suite(args.sensors, random.Random(args.seed))
        self.cell, self.name, self.period = args.cell, args.name, 1.0 / args.rate
        self.id = uuid.uuid4().hex[:12]
        self.seq = 0
        self.now = 0.0
        self.seen: dict[str, int] = {}
        self.world: set[str] | None = None
        self.rows: dict[int, list[dict[str, Any]]] = {}
        self.virtual = False
        self.taken = 0.0
        """The job time of the latest frame: the next is due a period later."""
        self.done = False
        config = zenoh.Config()
        config.insert_json5("mode", '"client"')  # routed by the run's process
        config.insert_json5("scouting/multicast/enabled", "false")
        config.insert_json5("listen/endpoints", "[]")
        config.insert_json5("connect/endpoints", json.dumps(args.connect))
        self.session = zenoh.open(config)
        self.inbox: queue.SimpleQueue[tuple[str, bytes, str]] = queue.SimpleQueue()

        def arrived(sample: zenoh.Sample) -> None:  # Zenoh's thread: queue it, nothing more
            origin = sample.attachment.to_bytes().decode() if sample.attachment else ""
            self.inbox.put((str(sample.key_expr), sample.payload.to_bytes(), origin))

        prefix = f"symbiont/{self.cell}"
        self.subs = [  # every message: the clock barrier counts what each process has seen
            self.session.declare_subscriber(f"{prefix}/*", arrived),
            self.session.declare_subscriber(f"{prefix}/@clock/*", arrived),
        ]
        self.token = self.session.liveliness().declare_token(f"{prefix}/@module/{self.name}")

    def publish(self) -> None:
        """A SensorReading of every sensor, taken now (nothing before the world is known)."""
        if self.world is None:
            return
        self.taken = self.now
        for sensor, value in self.suite.read_sensors(self.world).items():
            self.seq += 1
            message = {"type": "SensorReading", "time_s": self.now, "sender": self.name,
                       "sensor": sensor, "value": value}  # fmt: skip
            self.session.put(
                f"symbiont/{self.cell}/SensorReading",
                json.dumps(message, separators=(",", ":")).encode(),
                attachment=f"{self.id}:{self.seq}".encode(),
                congestion_control=zenoh.CongestionControl.BLOCK,
            )

    def apply(self, subtask_id: int) -> None:
        """A subtask done: its EMT rows change the world (an action that cannot happen, a
        precondition false, ends it: a dropped part is not placed)."""
        world = self.world if self.world is not None else set()
        for row in self.rows.get(subtask_id, ()):
            if not all(any(match(p, c) is not None for c in world) for p in row["preconditions"]):
                return
            world -= {c for c in world for d in row["delete"] if match(d, c) is not None}
            world |= set(row["add"])

    def handle(self, key: str, payload: bytes, origin: str) -> None:
        kind = key.rsplit("/", 1)[-1]
        sender, _, seq = origin.partition(":")
        if seq.isdigit():
            self.seen[sender] = int(seq)
        if kind not in WANTED and "/@clock/" not in key:
            return
        try:
            m = json.loads(payload)
        except ValueError:
            print(f"{key}: not JSON, dropped", file=sys.stderr)
            return
        if "/@clock/" in key:
            if kind == "advance":
                self.now = max(self.now, float(m["t"]))
                self.publish()
            elif kind == "barrier":
                self.virtual = True
                self.session.put(f"symbiont/{self.cell}/@clock/quiescent", json.dumps({
                    "round": m["round"], "bus": self.id, "modules": [self.name],
                    "sent": self.seq, "seen": self.seen,
                    "next": self.taken + self.period if self.world is not None else None,
                }).encode())  # fmt: skip
            elif kind == "over":
                self.done = True
            return
        self.now = max(self.now, float(m.get("time_s", 0.0)))
        if kind == "PlanRequested" and self.world is None:
            self.world = set(m["state"])
        elif kind in ("PlanReady", "PlanRevised"):
            rows = iter(m["emt"])
            for s in m["task_tree"]["subtasks"]:
                self.rows[s["id"]] = [next(rows) for _ in s["elements"]]
            return
        elif kind == "SubtaskCompleted" and m.get("outcome") != "failure":
            self.apply(m["subtask_id"])
        elif kind == "FaultInjected" and m["kind"] == "drop" and self.world is not None:
            self.world -= {c for c in self.world if c.startswith("Grasped(")}
            self.world.add("Handempty")
        elif kind in ("JobCompleted", "JobAborted"):
            self.done = True
            return
        self.publish()

    def serve(self) -> None:
        print(f"{self.name}: serving cell {self.cell}", flush=True)
        due = time.monotonic()
        while not self.done:
            try:
                self.handle(*self.inbox.get(timeout=max(0.0, due - time.monotonic())))
            except queue.Empty:
                pass
            if time.monotonic() >= due:  # on a real clock: every sensor at the rate
                due += self.period
                if not self.virtual:
                    self.publish()
        print(f"{self.name}: the job ended at {self.now:.1f} s; {self.seq} readings", flush=True)
        self.token.undeclare()
        self.session.close()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("sensors", help="the job's sensors.toml")
    p.add_argument("--name", default="sensors", help="the module this adapter is (sensors)")
    p.add_argument("--cell", required=True, help="the cell's name (symbiont run prints it)")
    p.add_argument("--connect", action="append", default=[], help="Zenoh endpoint of the run")
    p.add_argument("--rate", type=float, default=1.0, help="frames a second of job time (1)")
    p.add_argument("--seed", type=int, default=0, help="the seed of the sensors' noise")
    Adapter(p.parse_args()).serve()


if __name__ == "__main__":
    main()
