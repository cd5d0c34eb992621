"""The fault soak: many seeded runs of a job, each with random faults and scripted answers.

Issue 5's robustness test, and a tool for anyone building a cell: every run must reach the
goal or stop with a clear, logged reason -- no exception, no hang, no run whose world model
disagrees with the simulated cell on a condition the sensors can see (3.2.3). ``soak`` runs
them and sorts the outcomes; ``random_scenario`` draws one run's faults and answers:

* with probability 0.6, drops during ``Move_Arm`` (each with p ~ U(0, 0.08));
* 0.4: grasps that miss (``Grasp``, p ~ U(0, 0.1));
* 0.2: a resource slow by a factor ~ U(1, 8);
* 0.1: a sensor that sticks from a random plan step on;
* the human's first six answers drawn from replan (twice as likely), reallocate, ignore,
  then replan or ignore for ever.

Outcomes (``SoakRun.outcome``):

* ``reached the goal`` -- the job's goal holds in the simulated cell itself;
* ``completed, unverified`` -- the Monitor set a sensor aside as faulty, and what only that
  sensor could see was taken from the plan: the world model agrees with the cell on
  everything the other sensors can tell, but a fault they cannot see may have gone unseen;
* ``stopped: ...`` -- the job was aborted, with its reason (its first words name the kind);
  at the end of the plan the goal is checked like any step, so no run stops because "the
  plan ran out": the human (the script) is asked, and ``ignore`` ends it "goal not reached";
* ``ERROR: ...`` -- an exception: always a bug.

A completed run whose goal does not hold in the cell, with no sensor set aside, would be a
Monitor that claims success it did not see: ``SoakReport.problems`` lists it, with every
run that disagrees with the cell or ended without a reason.
"""

from __future__ import annotations

import random
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

from symbiont.allocation.learning import Learner
from symbiont.allocation.resources import Resources
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import Fault, Scenario
from symbiont.job import Job

REACHED = "reached the goal"
UNVERIFIED = "completed, unverified"


@dataclass(frozen=True, slots=True)
class SoakRun:
    """One run of the soak: its scenario and what came of it."""

    index: int
    scenario: Scenario
    seconds: float
    summary: RunSummary | None
    error: str = ""

    @property
    def outcome(self) -> str:
        s = self.summary
        if s is None:
            return f"ERROR: {self.error}"
        if s.completed:
            return REACHED if s.goal_reached else UNVERIFIED
        return f"stopped: {_kind_of(s.reason)}"

    @property
    def problem(self) -> str:
        """Why this run breaks the soak's promise, or ''."""
        s = self.summary
        if s is None:
            return self.outcome
        if not s.completed and not s.reason:
            return "ended without completing and without a reason"
        if "plan ran out" in s.reason:
            return "the plan ran out and nobody was asked about the goal"
        if s.disagreements:
            return f"world model disagrees with the cell on {', '.join(s.disagreements)}"
        if s.completed and not s.goal_reached and not s.set_aside:
            return "completed, but the goal does not hold in the cell"
        return ""


@dataclass(frozen=True, slots=True)
class SoakReport:
    runs: tuple[SoakRun, ...]

    def counts(self) -> Counter[str]:
        return Counter(r.outcome for r in self.runs)

    @property
    def problems(self) -> tuple[SoakRun, ...]:
        return tuple(r for r in self.runs if r.problem)

    def fault_counts(self) -> Counter[str]:
        """Faults that happened, by kind, over all runs."""
        return Counter(f.kind for r in self.runs if r.summary for f in r.summary.faults)

    def incident_counts(self) -> Counter[str]:
        """What the Monitor found, by check, over all runs."""
        return Counter(i.check for r in self.runs if r.summary for i in r.summary.incidents)


def random_scenario(
    rng: random.Random, resources: tuple[str, ...], sensors: tuple[str, ...], steps: int
) -> Scenario:
    """One run's faults and answers (see the module docstring)."""
    faults = []
    if rng.random() < 0.6:
        faults.append(Fault("drop", action="Move_Arm", probability=rng.uniform(0.0, 0.08)))
    if rng.random() < 0.4:
        faults.append(Fault("miss", action="Grasp", probability=rng.uniform(0.0, 0.1)))
    if rng.random() < 0.2:
        faults.append(Fault("slow", resource=rng.choice(resources), factor=rng.uniform(1, 8)))
    if rng.random() < 0.1:
        faults.append(Fault("stuck", sensor=rng.choice(sensors), step=rng.randint(1, steps)))
    answers = tuple(rng.choice(["replan", "replan", "reallocate", "ignore"]) for _ in range(6))
    return Scenario(tuple(faults), answers, rng.choice(["replan", "ignore"]))


def soak(
    job: Job,
    resources: Resources,
    monitoring: Monitoring,
    *,
    runs: int = 500,
    seed: int = 2026,
    sensors: tuple[str, ...] = ("tactile", "gripper_width"),
    steps: int = 119,
    progress: Callable[[SoakRun], None] | None = None,
) -> SoakReport:
    """``runs`` seeded runs of ``job``, run ``i`` with seed ``i`` and a scenario drawn from
    ``random.Random(seed)``; each learns capabilities afresh from ``resources`` (3.1), as
    ``symbiont run`` does with a new learned file. ``monitoring`` gives the sensor model,
    fixes and options; its scenario is replaced per run. ``sensors`` may stick; ``steps`` bounds the
    plan step a sensor sticks at."""
    rng = random.Random(seed)
    out = []
    for i in range(runs):
        scenario = random_scenario(rng, resources.names, sensors, steps)
        each = Monitoring(monitoring.model, monitoring.fixes, monitoring.options, scenario)
        start = time.perf_counter()
        try:
            summary: RunSummary | None = run_job(
                job, resources, seed=i, runs=None, monitoring=each, learner=Learner(resources)
            )
            error = ""
        except Exception as e:  # noqa: BLE001 -- the soak reports every exception as a bug
            summary, error = None, f"{type(e).__name__}: {e}"
        run = SoakRun(i, scenario, time.perf_counter() - start, summary, error)
        if progress is not None:
            progress(run)
        out.append(run)
    return SoakReport(tuple(out))


def _kind_of(reason: str) -> str:
    """The first clause of an abort's reason: what kind of stop it was."""
    head = reason.split(":", 1)[0].split(";", 1)[0]
    for long, short in _KINDS:
        if head.startswith(long):
            return short
    return head[:60]


_KINDS = (
    ("the plan ran out", "the plan ran out before the goal held"),
    ("goal not reached, accepted", "goal not reached, accepted"),
    ("goal not reached", "goal not reached, no recovery could act"),
    ("stopped by the", "stopped by the human"),
    ("gave up after", "gave up: recoveries in a row without progress"),
    ("no recovery from", "no recovery"),
    ("the human did not approve", "the human rejected the revised plan"),
)
