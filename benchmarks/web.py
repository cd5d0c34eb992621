"""The web page under load: bus message -> DOM update latency at 200 messages/s, first paint.

    .venv/bin/python benchmarks/web.py [--rate 200] [--seconds 10]

Serves one run's page (``symbiont.interface.web``: the hub and the uvicorn server, on
127.0.0.1) to Debian's Chromium driven by Playwright. The messages are a real run's: the
Cranfield job with the drop-lever scenario, in virtual time, its whole log as the page's
history, then its execution messages (dispatches, readings' discrepancies, world-model
updates, completions) replayed at ``--rate`` per second, each tagged with a sequence number.
The page (``?bench=1``) acknowledges each message on the websocket once it has applied it and
the browser has run the frame that draws it; the latency is from the message's hand-over to
the hub (the bus sink) to that acknowledgement's arrival, so it includes the trip back.

First paint is the page's ``first-contentful-paint`` with the whole run as history, and the
time until that history is on screen (``job-state`` reads ``completed``), from navigation.
Targets (issue 13): p99 <= 100 ms at 200 messages/s, first paint <= 1 s. Writes
``benchmarks/results/web.json``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import time
from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.bus.messages import Message, to_json
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, run_job
from symbiont.execution.scenario import read_scenario
from symbiont.interface.web.hub import Hub
from symbiont.interface.web.server import WebServer
from symbiont.job import load_job, read_job_file
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from _common import machine, write_results

HERE = Path(__file__).resolve().parent
JOB = HERE.parent / "examples" / "cranfield"
LIVE = ("Dispatch", "SubtaskStarted", "SubtaskCompleted", "WorldModelUpdated", "Discrepancy")


def recorded_run() -> list[Message]:
    job = load_job(read_job_file(JOB))
    resources = read_resources(JOB / "resources.toml")
    model = read_sensor_model(JOB / "sensors.toml")
    fixes = read_plan_fixes(JOB / "recovery.toml", job.problem.types, job.problem.rules)
    scenario = read_scenario(JOB / "scenarios" / "drop-lever.toml")
    messages: list[Message] = []
    summary = run_job(
        job, resources, runs=None, watch=messages.append,
        monitoring=Monitoring(model, fixes, MonitorOptions(), scenario),
    )  # fmt: skip
    if not summary.completed:
        raise SystemExit(f"the recorded run did not complete: {summary.reason}")
    return messages


def percentile(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=200.0, help="messages per second")
    ap.add_argument("--seconds", type=float, default=10.0, help="how long to stream")
    ap.add_argument("--output", type=Path, default=HERE / "results" / "web.json")
    args = ap.parse_args()
    chromium = shutil.which("chromium")
    if chromium is None:
        print("benchmarks/web.py needs Debian's chromium (apt-get install chromium)")
        return 1
    from playwright.sync_api import sync_playwright

    messages = recorded_run()
    live = [json.loads(to_json(m)) for m in messages if type(m).__name__ in LIVE]
    hub = Hub({"job": "Cranfield Benchmark assembly", "human_web": False, "person": "",
               "resources": ["human", "robot"]}, bench=True)  # fmt: skip
    for m in messages:
        hub.sink(m)
    server = WebServer(hub, "127.0.0.1", 0, None)
    server.start()
    n = int(args.rate * args.seconds)
    sent: dict[int, float] = {}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            paints = []
            for _ in range(5):  # first paint, a fresh browser context each time
                page = browser.new_context(viewport={"width": 1280, "height": 900}).new_page()
                page.goto(server.url)
                page.wait_for_function(
                    "document.querySelector('[data-testid=job-state]').textContent === 'completed'"
                )
                paints.append(
                    page.evaluate(
                        "() => ({fcp: performance.getEntriesByName('first-contentful-paint')[0]"
                        ".startTime, history: performance.now()})"
                    )
                )
                page.context.close()
            page = browser.new_context(viewport={"width": 1280, "height": 900}).new_page()
            page.goto(server.url + "?bench=1")
            page.wait_for_function(
                "document.querySelector('[data-testid=job-state]').textContent === 'completed'"
            )
            start = time.perf_counter()
            for i in range(n):
                due = start + i / args.rate
                while (delay := due - time.perf_counter()) > 0:
                    time.sleep(delay)
                frame = dict(live[i % len(live)])
                frame["seq"] = i
                text = json.dumps(frame)
                sent[i] = time.perf_counter()
                hub.broadcast(text)
            deadline = time.perf_counter() + 10
            while len(hub.acks) < n and time.perf_counter() < deadline:
                page.wait_for_timeout(50)
            browser.close()
    finally:
        server.stop()
    latencies = [(hub.acks[i] - sent[i]) * 1000 for i in sent if i in hub.acks]
    fcp = [p["fcp"] for p in paints]
    history = [p["history"] for p in paints]
    result = {
        "benchmark": "web",
        "machine": machine(),
        "rate_per_s": args.rate,
        "messages": n,
        "acknowledged": len(latencies),
        "history_messages": len(messages),
        "latency_ms": {
            "p50": statistics.median(latencies),
            "p99": percentile(latencies, 99),
            "max": max(latencies),
        },
        "first_contentful_paint_ms": {"median": statistics.median(fcp), "max": max(fcp)},
        "history_on_screen_ms": {"median": statistics.median(history), "max": max(history)},
        "targets": {"p99_ms": 100, "first_paint_ms": 1000},
    }
    write_results(args.output, result)
    lat, fp, hs = (
        result["latency_ms"],
        result["first_contentful_paint_ms"],
        result["history_on_screen_ms"],
    )
    rows = [
        (f"update latency at {args.rate:g} msg/s, ms", lat["p50"], lat["p99"]),
        ("first contentful paint, ms", fp["median"], fp["max"]),
        (f"whole history ({len(messages)} msgs) on screen, ms", hs["median"], hs["max"]),
    ]
    print(f"{'measure':<42} {'median':>9} {'p99/max':>9}")
    for name, a, b in rows:
        print(f"{name:<42} {a:>9.1f} {b:>9.1f}")
    print(f"{len(latencies)} of {n} messages acknowledged; results: {args.output}")
    ok = lat["p99"] <= 100 and fp["max"] <= 1000 and len(latencies) == n
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
