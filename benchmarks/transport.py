"""The transports compared: request/reply round trip, publish throughput, a whole run.

    .venv/bin/python benchmarks/transport.py [--round-trips 2000] [--messages 20000]

On loopback, for ``InProcessBus`` and ``ZenohBus``: the round trip of a request answered by
another Zenoh session in another process (p50, p99), the publish throughput of one bus to a
subscriber in another process (messages/s, none lost), and the whole Cranfield run in
virtual time in-process, on Zenoh in one process, and on Zenoh with the robot in a process of
its own (``symbiont serve robot``), and with every module but the executive and the human
interface in a process of its own (planner, allocator, cell, robot, sensors, Monitor). Writes
``benchmarks/results/transport.json``.
And how soon a module that is gone is noticed: in a run with the robot in a process of its own,
the robot is killed (SIGKILL) at every ``--kill-every``-th subtask dispatched to it, and the wall
time from the kill to the executive's ``ModuleStatus`` (present: false) -- dispatching stopped,
the human told -- is measured; a new robot is started then (issue 11: "noticed within 1 s").
And the sensor stream: an external sensor process (``zenoh`` and the standard library only,
as ``examples/adapters/sensors.py``) publishing ``SensorReading``s at ``--sensor-rate`` per
second for ``--sensor-seconds``, counted as delivered messages at a ``ZenohBus`` receiver.
Targets (issue 11): p50 round trip <= 1 ms on Zenoh; 10,000 SensorReadings/s from an external
sensor process with none lost; the one-process Zenoh run within 3x the in-process run's wall
time; a killed module noticed within 1 s.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.bus.bus import InProcessBus
from symbiont.bus.messages import (
    Dispatch,
    GoalGiven,
    JobAborted,
    Message,
    ModuleStatus,
    PlanFailed,
    SensorReading,
)
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, run_job
from symbiont.execution.scenario import Scenario
from symbiont.job import load_job, read_job_file
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from _common import machine, write_results

HERE = Path(__file__).resolve().parent
JOB_DIR = HERE.parent / "examples" / "cranfield"

PEER = """
import sys
from symbiont.bus.messages import GoalGiven, JobAborted, PlanFailed
from symbiont.bus.zenoh import ZenohBus
bus = ZenohBus("bench", listen=[], connect=[sys.argv[1]])
count = [0]
bus.respond(GoalGiven, lambda m: PlanFailed(time_s=0, sender="p", correlation_id=m.correlation_id,
                                            reason="-"))
bus.subscribe(JobAborted, lambda m: count.__setitem__(0, count[0] + 1))
bus.announce("peer")
while count[0] < int(sys.argv[2]):
    bus.wait(0.05)
    bus.run_until_idle()
print(count[0], flush=True)
bus.close()
"""


SENSOR = """
import json, sys, time, zenoh
endpoint, rate, seconds = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
config = zenoh.Config()
config.insert_json5("mode", '"client"')
config.insert_json5("scouting/multicast/enabled", "false")
config.insert_json5("connect/endpoints", json.dumps([endpoint]))
session = zenoh.open(config)
token = session.liveliness().declare_token("symbiont/bench/@module/sensors")
publisher = session.declare_publisher(
    "symbiont/bench/SensorReading", congestion_control=zenoh.CongestionControl.BLOCK
)
sys.stdin.readline()  # go
total, start = int(rate * seconds), time.perf_counter()
for i in range(total):
    due = start + i / rate
    while time.perf_counter() < due:
        pass
    reading = {"type": "SensorReading", "time_s": i / rate, "sender": "sensors",
               "sensor": "tactile", "value": i % 2}
    publisher.put(json.dumps(reading, separators=(",", ":")).encode(),
                  attachment=f"sensors:{i + 1}".encode())
print(total, time.perf_counter() - start, flush=True)
sys.stdin.readline()
"""


def sensor_stream(rate: float, seconds: float) -> dict[str, float]:
    """Readings from an external sensor process at ``rate``/s, counted where they arrive."""
    endpoint = free_endpoint()
    with ZenohBus("bench", listen=[endpoint]) as bus:
        got: list[SensorReading] = []
        bus.subscribe(SensorReading, got.append)
        sensor = subprocess.Popen(
            [sys.executable, "-c", SENSOR, endpoint, str(rate), str(seconds)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert sensor.stdin is not None and sensor.stdout is not None
        while "sensors" not in bus.present():
            bus.wait(0.1)
        sensor.stdin.write("go\n")
        sensor.stdin.flush()
        total = int(rate * seconds)
        quiet = 0
        while len(got) < total and quiet < 50:  # 5 s with nothing more: the rest is lost
            before = len(got)
            bus.wait(0.1)
            bus.run_until_idle()
            quiet = quiet + 1 if len(got) == before else 0
        sent, sending_s = sensor.stdout.readline().split()
        sensor.stdin.write("done\n")
        sensor.stdin.flush()
        sensor.wait(timeout=60)
    return {
        "sensor_readings_sent": int(sent),
        "sensor_send_per_s": int(sent) / float(sending_s),
        "sensor_readings_received": len(got),
        "sensor_readings_lost": int(sent) - len(got),
        "sensor_readings_in_order": float(
            all(a.time_s < b.time_s for a, b in zip(got, got[1:], strict=False))
        ),
    }


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def answer(m: GoalGiven) -> PlanFailed:
    return PlanFailed(time_s=0, sender="p", correlation_id=m.correlation_id, reason="-")


def timed_requests(bus: InProcessBus | ZenohBus, n: int) -> list[float]:
    """The seconds of each of ``n`` requests answered by the bus's responder of GoalGiven."""
    out = []
    for _ in range(n):
        t = time.perf_counter()
        bus.request(GoalGiven(time_s=0, sender="h", job="j", goal=()))
        out.append(time.perf_counter() - t)
        bus.run_until_idle()
    return out


def in_process_round_trip(n: int) -> list[float]:
    bus = InProcessBus()
    bus.respond(GoalGiven, answer)
    return timed_requests(bus, n)


def zenoh_figures(round_trips: int, messages: int) -> dict[str, float]:
    endpoint = free_endpoint()
    with ZenohBus("bench", listen=[endpoint]) as bus:
        peer = subprocess.Popen(
            [sys.executable, "-c", PEER, endpoint, str(messages)],
            stdout=subprocess.PIPE,
            text=True,
        )
        while "peer" not in bus.present():
            bus.wait(0.1)
        times = timed_requests(bus, round_trips)
        message = JobAborted(time_s=0, sender="e", job="j", reason="r")
        t = time.perf_counter()
        for _ in range(messages):
            bus.publish(message)
        bus.run_until_idle()
        out, _ = peer.communicate(timeout=600)
        elapsed = time.perf_counter() - t
    return {
        "zenoh_round_trip_p50_ms": 1000 * statistics.median(times),
        "zenoh_round_trip_p99_ms": 1000 * percentile(times, 0.99),
        "zenoh_publish_per_s": messages / elapsed,
        "zenoh_published": messages,
        "zenoh_received_by_peer": int(out.strip() or 0),
    }


def serve(module: str, endpoint: str) -> subprocess.Popen[bytes]:
    """``symbiont serve MODULE`` of the Cranfield job on cell ``bench``, at ``endpoint``."""
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "symbiont.interface.cli",
            "serve",
            module,
            str(JOB_DIR),
            "--connect",
            endpoint,
            "--cell",
            "bench",
        ],  # fmt: skip
        stdout=subprocess.DEVNULL,
    )


def present(bus: ZenohBus, modules: tuple[str, ...]) -> None:
    while not set(modules) <= bus.present():
        bus.wait(0.1)


def whole_runs(repeats: int) -> dict[str, float]:
    job = load_job(read_job_file(JOB_DIR))
    resources = read_resources(JOB_DIR / "resources.toml")
    served = ("planner", "allocator", "cell", "robot", "sensors", "monitor")
    watched = Monitoring(
        read_sensor_model(JOB_DIR / "sensors.toml"),
        read_plan_fixes(JOB_DIR / "recovery.toml", job.problem.types, job.problem.rules),
        MonitorOptions(),
        Scenario(),
    )
    walls: dict[str, list[float]] = {
        "in_process": [],
        "in_process_monitored": [],
        "zenoh": [],
        "zenoh_external_robot": [],
        "zenoh_six_served": [],
    }
    with tempfile.TemporaryDirectory() as runs:
        for _ in range(repeats):
            t = time.perf_counter()
            run_job(job, resources, runs=Path(runs))
            walls["in_process"].append(time.perf_counter() - t)
            with ZenohBus("bench", listen=[free_endpoint()]) as bus:
                t = time.perf_counter()
                run_job(job, resources, runs=Path(runs), bus=bus)
                walls["zenoh"].append(time.perf_counter() - t)
            t = time.perf_counter()
            run_job(job, resources, runs=Path(runs), monitoring=watched)
            walls["in_process_monitored"].append(time.perf_counter() - t)
            for name, modules, how in (
                ("zenoh_external_robot", ("robot",), None),
                ("zenoh_six_served", served, watched),
            ):
                endpoint = free_endpoint()
                with ZenohBus("bench", listen=[endpoint]) as bus:
                    started = [serve(m, endpoint) for m in modules]
                    present(bus, modules)
                    t = time.perf_counter()
                    s = run_job(
                        job, resources, runs=Path(runs), bus=bus, external=modules, monitoring=how
                    )
                    walls[name].append(time.perf_counter() - t)
                    if not s.completed:
                        raise SystemExit(f"the {name} run did not complete: {s.reason}")
                    for p in started:
                        p.wait(timeout=60)
    return {f"run_{k}_s": statistics.median(v) for k, v in walls.items()}


def notice_figures(kill_every: int) -> dict[str, float]:
    """Kill the served robot at every ``kill_every``-th dispatch to it; the wall time from
    each kill to the executive's ModuleStatus(present=False) (see the module docstring)."""
    job = load_job(read_job_file(JOB_DIR))
    resources = read_resources(JOB_DIR / "resources.toml")
    endpoint = free_endpoint()
    robots: list[subprocess.Popen[bytes]] = []
    to_robot = 0
    killed_at: list[float] = []
    noticed_ms: list[float] = []

    def watch(m: Message) -> None:
        nonlocal to_robot
        if isinstance(m, Dispatch) and m.resource == "robot":
            to_robot += 1
            if to_robot % kill_every == 0:
                killed_at.append(time.perf_counter())
                robots[-1].kill()
        if isinstance(m, ModuleStatus) and not m.present and len(killed_at) > len(noticed_ms):
            noticed_ms.append(1000 * (time.perf_counter() - killed_at[-1]))
            robots[-1].wait(timeout=30)
            robots.append(serve("robot", endpoint))

    with tempfile.TemporaryDirectory() as runs, ZenohBus("bench", listen=[endpoint]) as bus:
        robots.append(serve("robot", endpoint))
        present(bus, ("robot",))
        s = run_job(job, resources, runs=Path(runs), bus=bus, external=("robot",), watch=watch)
        for p in robots:
            if p.poll() is None:
                p.kill()
            p.wait(timeout=30)
    if not s.completed or not noticed_ms:
        raise SystemExit(f"the run with the robot killed did not complete: {s.reason}")
    return {
        "module_kills": float(len(noticed_ms)),
        "module_gone_noticed_p50_ms": statistics.median(noticed_ms),
        "module_gone_noticed_max_ms": max(noticed_ms),
    }


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--round-trips", type=int, default=2000)
    p.add_argument("--messages", type=int, default=20000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--sensor-rate", type=float, default=10_000.0)
    p.add_argument("--sensor-seconds", type=float, default=3.0)
    p.add_argument("--kill-every", type=int, default=6, help="robot dispatches between kills")
    p.add_argument("--only-zenoh", action="store_true", help="the round trip and the sensors")
    args = p.parse_args()
    local = in_process_round_trip(args.round_trips)
    figures: dict[str, float] = {
        "in_process_round_trip_p50_ms": 1000 * statistics.median(local),
        "in_process_round_trip_p99_ms": 1000 * percentile(local, 0.99),
    }
    bus = InProcessBus()
    seen: list[Message] = []
    bus.subscribe(JobAborted, seen.append)
    t = time.perf_counter()
    for _ in range(args.messages):
        bus.publish(JobAborted(time_s=0, sender="e", job="j", reason="r"))
    bus.run_until_idle()
    figures["in_process_publish_per_s"] = args.messages / (time.perf_counter() - t)
    figures.update(zenoh_figures(args.round_trips, args.messages))
    figures.update(sensor_stream(args.sensor_rate, args.sensor_seconds))
    if not args.only_zenoh:
        figures.update(whole_runs(args.repeats))
        figures["zenoh_run_over_in_process"] = figures["run_zenoh_s"] / figures["run_in_process_s"]
        figures.update(notice_figures(args.kill_every))
    for k, v in figures.items():
        print(f"{k:34} {v:12.3f}")
    write_results(HERE / "results" / "transport.json", {"machine": machine(), "figures": figures})
    return 0


if __name__ == "__main__":
    sys.exit(main())
