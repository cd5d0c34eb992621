"""Benchmark: does capability learning converge, and does exploration let a resource win
back work? (report 3.1, issue 14)

Not a test (``tests/execution/test_learning_convergence.py`` holds the pass/fail part). It
runs the Cranfield job 30 times in a simulated cell whose truth differs from the estimates,
each run learning from the ones before (``execution/learning_trial.py``; in-process, virtual
time, the Automated Monitor off), in four series:

* **better, explore** -- estimates ``learning/robot-underrated.toml`` (the robot's Insert jams
  9 times in 20), truth ``learning/truth-robot-better.toml`` (5 s, 95 % seated), ``--explore
  0.02``;
* **better, exploit** -- the same without exploration: the robot is never given an Insert;
* **worse, explore** / **worse, exploit** -- the job's own estimates, truth
  ``learning/truth-robot-worse.toml`` (the robot's Insert 10 s, 6 in 10 jam).

For each it prints the regret per run (the exploiting allocation's expected makespan under the
truth over the truth's own best, minus 1), how many Inserts the robot did, and at the end,
for every action done at least 20 times, the learned mean duration and p_success with their
95 % credible intervals against the truth. ``--trials K`` repeats the explore series with
seeds offset by 30, 60, ... to count how often the intervals hold the truth. Writes
``benchmarks/results/learning.json`` and the learning curves ``learning.png``.

    .venv/bin/python benchmarks/learning.py            # 4 series of 30 runs, about a minute
    .venv/bin/python benchmarks/learning.py --trials 4
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.allocation.exploration import parse_budget, regret
from symbiont.allocation.resources import read_resources
from symbiont.execution.learning_trial import judge, learning_trial
from symbiont.job import load_job, read_job_file
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import build_task_tree

from _common import machine, write_results

ROOT = Path(__file__).resolve().parent.parent
HERE = ROOT / "benchmarks" / "learning"
RESULTS = ROOT / "benchmarks" / "results"
BUDGET = "0.02"
SERIES = (
    ("better, explore", "robot-underrated.toml", "truth-robot-better.toml", True),
    ("better, exploit", "robot-underrated.toml", "truth-robot-better.toml", False),
    ("worse, explore", None, "truth-robot-worse.toml", True),
    ("worse, exploit", None, "truth-robot-worse.toml", False),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--trials", type=int, default=1, help="explore series repeated")
    parser.add_argument("--output", type=Path, default=RESULTS / "learning.json")
    parser.add_argument("--plot", type=Path, default=RESULTS / "learning.png")
    args = parser.parse_args()
    console = Console(highlight=False, width=130)
    job = load_job(read_job_file(ROOT / "examples" / "cranfield"))
    assert job.inputs.resources is not None
    tree = build_task_tree(job.name, GoalStackPlanner().plan(job.problem).steps, job.groupings)
    payload: dict[str, Any] = {"machine": machine(), "runs": args.runs, "budget": BUDGET}
    series = []
    for name, estimates_file, truth_file, explore in SERIES:
        estimates = read_resources(
            HERE / estimates_file if estimates_file else job.inputs.resources
        )
        truth = read_resources(HERE / truth_file)
        trials = []
        for trial in range(args.trials if explore else 1):
            started = time.perf_counter()
            runs, learner = learning_trial(
                job,
                estimates,
                truth,
                runs=args.runs,
                budget=parse_budget(BUDGET) if explore else None,
                first_seed=trial * args.runs,
            )
            seconds = time.perf_counter() - started
            judged = judge(learner, truth)
            trials.append(
                {
                    "first_seed": trial * args.runs,
                    "seconds": seconds,
                    "prior_regret": regret(tree, estimates, truth).fraction,
                    "regret": [r.regret.fraction for r in runs],
                    "robot_inserts": [
                        sum(n for res, a, n in r.by_action if (res, a) == ("robot", "Insert"))
                        for r in runs
                    ],
                    "explored": [len(r.explored) for r in runs],
                    "judged": [
                        {
                            "resource": j.resource,
                            "action": j.action,
                            "observations": j.observations,
                            "true_mean_s": j.true_mean_s,
                            "mean_s": j.mean_s,
                            "mean_s_95": list(j.mean_s_95),
                            "true_p": j.true_p,
                            "p_success": j.p_success,
                            "p_success_95": list(j.p_success_95),
                            "in_intervals": j.in_intervals,
                            "within": j.within(),
                        }
                        for j in judged
                    ],
                }
            )
        series.append(
            {"name": name, "estimates": estimates_file or "examples/cranfield/resources.toml",
             "truth": truth_file, "explore": explore, "trials": trials}
        )  # fmt: skip
        print_series(console, series[-1])
    payload["series"] = series
    write_results(args.output, payload)
    plot(series, args.plot)
    console.print(f"wrote {args.output} and {args.plot}")


def print_series(console: Console, s: dict[str, Any]) -> None:
    first = s["trials"][0]
    table = Table(
        title=f"{s['name']}: regret and the robot's Inserts per run", title_justify="left"
    )
    for column in ("run", "regret", "robot Inserts", "explored"):
        table.add_column(column, justify="right")
    table.add_row("prior", f"{first['prior_regret']:.2%}", "", "")
    for i, (r, n, e) in enumerate(
        zip(first["regret"], first["robot_inserts"], first["explored"], strict=True), start=1
    ):
        if i <= 5 or i % 5 == 0:
            table.add_row(str(i), f"{r:.2%}", str(n), str(e))
    console.print(table)
    judged = Table(title=f"{s['name']}: learned vs truth, actions done 20 times or more",
                   title_justify="left")  # fmt: skip
    for column in ("resource", "action", "obs", "mean s [95 %]", "true", "p [95 %]", "true", "ok"):
        judged.add_column(column, justify="left" if column in ("resource", "action") else "right")
    for j in first["judged"]:
        low, high = j["mean_s_95"]
        p_low, p_high = j["p_success_95"]
        judged.add_row(
            j["resource"], j["action"], str(j["observations"]),
            f"{j['mean_s']:.2f} [{low:.2f}, {high:.2f}]", f"{j['true_mean_s']:g}",
            f"{j['p_success']:.3f} [{p_low:.3f}, {p_high:.3f}]", f"{j['true_p']:g}",
            ("in" if j["in_intervals"] else "OUT") + (", within" if j["within"] else ", off"),
        )  # fmt: skip
    console.print(judged)
    for t in s["trials"]:
        held = sum(j["in_intervals"] for j in t["judged"])
        console.print(
            f"  seeds {t['first_seed']}..{t['first_seed'] + len(t['regret']) - 1}:"
            f" final regret {t['regret'][-1]:.2%}, truth in the 95 % intervals of"
            f" {held}/{len(t['judged'])} actions, {t['seconds']:.1f} s"
        )


def plot(series: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, case in zip(axes, ("better", "worse"), strict=True):
        for s in series:
            if not s["name"].startswith(case):
                continue
            style = "-" if s["explore"] else "--"
            for k, t in enumerate(s["trials"]):
                ys = [t["prior_regret"], *t["regret"]]
                first = t["first_seed"]
                seeds = f"seeds {first}..{first + len(t['regret']) - 1}"
                label = f"{s['name']}, {seeds}" if k <= 1 else None
                if k == 1 and len(s["trials"]) > 2:
                    label = f"{s['name']}, later seed ranges (lighter)"
                color = "C0" if s["explore"] else "C3"
                alpha = 1.0 if k == 0 else 0.35
                ax.plot(
                    range(len(ys)), [100 * y for y in ys], style, label=label, alpha=alpha,
                    color=color,
                )  # fmt: skip
        ax.axhline(2.0, color="grey", linewidth=0.8, linestyle=":")
        ax.text(len(ys) - 1, 2.1, "2 %", color="grey", ha="right", va="bottom")
        ax.set_title(f"robot {case} at Insert than estimated")
        ax.set_xlabel("runs learned from (0: the estimates alone)")
        ax.legend()
    axes[0].set_ylabel("regret of the exploiting allocation, % (under the truth)")
    fig.suptitle("Cranfield, 30 simulated runs: learning curves (--explore 0.02 vs none)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
