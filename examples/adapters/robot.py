"""A robot adapter for Symbiont: what you copy to connect your own arm (docs/adapters.md).

Standalone: only ``zenoh`` (``pip install eclipse-zenoh``) and the standard library, no
``import symbiont``. It plays a simulated robot from the job's ``resources.toml``: for every
``Dispatch`` to its resource it publishes ``SubtaskStarted``, takes the time the capability
parameters draw (normal, mean and spread, retried with the probability of success), and
publishes ``SubtaskCompleted``. Replace ``perform`` with calls to your controller.

    python examples/adapters/robot.py examples/cranfield/resources.toml \\
        --cell Cranfield_Benchmark_assembly --connect tcp/127.0.0.1:7447

with the run started as ``symbiont run examples/cranfield --approve --bus zenoh --external
robot``. The run keeps virtual time; the adapter takes part in its clock barrier (answers
``@clock/barrier`` with ``@clock/quiescent`` and runs what is due on ``@clock/advance``).

``--drop-at SUBTASK`` injects a fault: halfway through that subtask (its first attempt) the
arm drops what it holds and says so (``FaultInjected`` ``drop``, which ``sensors.py`` reads
into its world); the Automated Monitor sees it on the sensors and recovers (3.2.1, 3.3).
"""

from __future__ import annotations

import argparse
import heapq
import json
import queue
import random
import sys
import tomllib
import uuid
from typing import Any

import zenoh

Capability = dict[str, float]


def perform(
    elements: list[str],
    capabilities: dict[str, Capability],
    default: Capability,
    rng: random.Random,
) -> float:
    """How long the subtask takes: the simulated arm's draw (your controller goes here)."""
    seconds = 0.0
    for element in elements:
        c = capabilities.get(element.split("(", 1)[0], default)
        for _ in range(50):
            seconds += max(0.1 * c["mean_s"], rng.gauss(c["mean_s"], c["spread_s"]))
            if rng.random() < c["p_success"]:
                break
    return seconds


class Adapter:
    def __init__(self, args: argparse.Namespace) -> None:
        with open(args.resources, "rb") as f:
            data = tomllib.load(f)
        table = data["resources"][args.name]
        self.default = dict(table.get("default", {}))
        self.capabilities = {a: dict(c) for a, c in table.get("actions", {}).items()}
        self.name, self.cell = args.name, args.cell
        self.rng = random.Random(args.seed)
        self.id = uuid.uuid4().hex[:12]
        self.seq = 0
        self.now = 0.0
        self.seen: dict[str, int] = {}
        self.due: list[tuple[float, int, dict[str, Any]]] = []
        self.current: int | None = None
        self.drop_at: int | None = args.drop_at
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
        self.subs = [
            self.session.declare_subscriber(f"{prefix}/*", arrived),
            self.session.declare_subscriber(f"{prefix}/@clock/*", arrived),
        ]
        self.token = self.session.liveliness().declare_token(f"{prefix}/@module/{self.name}")

    def publish(self, message: dict[str, Any]) -> None:
        self.seq += 1
        self.session.put(
            f"symbiont/{self.cell}/{message['type']}",
            json.dumps(message, separators=(",", ":")).encode(),
            attachment=f"{self.id}:{self.seq}".encode(),
            congestion_control=zenoh.CongestionControl.BLOCK,
        )

    def control(self, name: str, data: dict[str, Any]) -> None:
        self.session.put(f"symbiont/{self.cell}/@clock/{name}", json.dumps(data).encode())

    def handle(self, key: str, payload: bytes, origin: str) -> None:
        kind = key.rsplit("/", 1)[-1]
        try:
            m = json.loads(payload)
        except ValueError:
            print(f"{key}: not JSON, dropped", file=sys.stderr)
            return
        if "/@clock/" in key:
            if kind == "advance":
                self.run_due(float(m["t"]))
            elif kind == "barrier":
                self.control("quiescent", {
                    "round": m["round"], "bus": self.id, "modules": [self.name],
                    "sent": self.seq, "seen": self.seen,
                    "next": self.due[0][0] if self.due else None,
                })  # fmt: skip
            elif kind == "over":
                self.done = True
            return
        sender, _, seq = origin.partition(":")
        if seq.isdigit():
            self.seen[sender] = int(seq)
        self.now = max(self.now, float(m.get("time_s", 0.0)))
        if kind == "Dispatch" and m["resource"] == self.name:
            self.current = m["subtask_id"]
            self.publish({"type": "SubtaskStarted", "time_s": self.now, "sender": self.name,
                          "subtask_id": m["subtask_id"], "resource": self.name})  # fmt: skip
            seconds = perform(m["elements"], self.capabilities, self.default, self.rng)
            heapq.heappush(self.due, (self.now + seconds, m["subtask_id"], {"actual_s": seconds}))
            if m["subtask_id"] == self.drop_at:  # once: the next attempt goes well
                self.drop_at = None
                heapq.heappush(self.due, (self.now + seconds / 2, m["subtask_id"], {"drop": 1}))
        elif kind == "SubtaskInterrupted" and m["resource"] == self.name:
            self.due = [d for d in self.due if d[1] != m["subtask_id"]]
            heapq.heapify(self.due)
        elif kind in ("JobCompleted", "JobAborted"):
            self.done = True

    def run_due(self, t: float) -> None:
        while self.due and self.due[0][0] <= t:
            at, subtask, result = heapq.heappop(self.due)
            self.now = max(self.now, at)
            if "drop" in result:
                self.publish({"type": "FaultInjected", "time_s": self.now, "sender": self.name,
                              "kind": "drop", "subtask_id": subtask,
                              "detail": "dropped what it held (--drop-at)"})  # fmt: skip
                continue
            self.publish({"type": "SubtaskCompleted", "time_s": self.now, "sender": self.name,
                          "subtask_id": subtask, "resource": self.name,
                          "actual_s": result["actual_s"], "outcome": "success"})  # fmt: skip
        self.now = max(self.now, t)

    def serve(self) -> None:
        print(f"{self.name}: serving cell {self.cell}", flush=True)
        while not self.done:
            try:
                self.handle(*self.inbox.get(timeout=0.5))
            except queue.Empty:
                continue
        print(f"{self.name}: the job ended at {self.now:.1f} s", flush=True)
        self.token.undeclare()
        self.session.close()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("resources", help="the job's resources.toml")
    p.add_argument("--name", default="robot", help="the resource this adapter is (robot)")
    p.add_argument("--cell", required=True, help="the cell's name (symbiont run prints it)")
    p.add_argument("--connect", action="append", default=[], help="Zenoh endpoint of the run")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--drop-at", type=int, metavar="SUBTASK", help="drop the part in SUBTASK")
    Adapter(p.parse_args()).serve()


if __name__ == "__main__":
    main()
