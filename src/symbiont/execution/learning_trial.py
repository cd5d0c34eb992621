"""Learning across runs, measured: a job run again and again in a cell whose truth differs
from the estimates, each run learning from the ones before (3.1).

``learning_trial`` runs ``job`` ``runs`` times in the simulated cell, every run with the same
``Learner`` (as a job with a learned file does from run to run), run ``i`` with seed
``first_seed + i``;
the cell's human and robot do as ``truth`` says, the DTA sees the ``estimates`` and what was
learned. With a ``budget`` each run explores (``exploration.Explorer``, draws seeded by the
run's seed, as ``symbiont run --explore BUDGET --seed i``). After each run it records the
regret of the exploiting allocation under the truth -- the learning curve -- and who did
what. ``converged`` judges the end: for every (resource, action) observed at least
``min_observations`` times, whether the truth's mean duration and ``p_success`` lie in the
95 % credible intervals and within the tolerances. Used by ``benchmarks/learning.py`` and
the convergence tests.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass

from symbiont.allocation.exploration import Budget, Explorer, Regret, regret
from symbiont.allocation.learning import Learner
from symbiont.allocation.posterior import CREDIBLE, DEFAULT_PRIOR_STRENGTH
from symbiont.allocation.resources import Resources
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.job import Job


@dataclass(frozen=True, slots=True)
class TrialRun:
    """One run of a learning trial."""

    seed: int
    summary: RunSummary
    regret: Regret
    """Of the exploiting allocation after the run, under the truth."""
    explored: tuple[int, ...]
    """The subtasks the run gave to a resource to learn."""
    by_action: tuple[tuple[str, str, int], ...]
    """(resource, action, subtasks) of what each resource did in the run."""


@dataclass(frozen=True, slots=True)
class Judgement:
    """How the learned figures of one resource at one action compare with the truth."""

    resource: str
    action: str
    observations: int
    true_mean_s: float
    mean_s: float
    mean_s_95: tuple[float, float]
    true_p: float
    p_success: float
    p_success_95: tuple[float, float]

    @property
    def in_intervals(self) -> bool:
        low, high = self.mean_s_95
        p_low, p_high = self.p_success_95
        return low <= self.true_mean_s <= high and p_low <= self.true_p <= p_high

    def within(self, p_tolerance: float = 0.05, mean_tolerance: float = 0.10) -> bool:
        return (
            abs(self.p_success - self.true_p) <= p_tolerance
            and abs(self.mean_s - self.true_mean_s) <= mean_tolerance * self.true_mean_s
        )


def learning_trial(
    job: Job,
    estimates: Resources,
    truth: Resources,
    *,
    runs: int = 30,
    budget: Budget | None = None,
    monitoring: Monitoring | None = None,
    prior_strength: float = DEFAULT_PRIOR_STRENGTH,
    first_seed: int = 0,
    progress: Callable[[TrialRun], None] | None = None,
) -> tuple[list[TrialRun], Learner]:
    """``runs`` runs of ``job`` learning as they go; the runs and the learner at the end."""
    learner = Learner(estimates, prior_strength)
    out = []
    for seed in range(first_seed, first_seed + runs):
        explorer = (
            None if budget is None else Explorer(learner, budget, random.Random(f"explore:{seed}"))
        )
        summary = run_job(
            job,
            estimates,
            seed=seed,
            runs=None,
            monitoring=monitoring,
            learner=learner,
            explorer=explorer,
            truth=truth,
            run_id=f"trial-{seed:03d}",
        )
        if summary.task_tree is None:
            raise ValueError(f"run {seed} of {job.name} made no plan: {summary.reason}")
        counts: dict[tuple[str, str], int] = {}
        for bar in summary.bars:
            action = bar.name.split("(", 1)[0]
            counts[(bar.resource, action)] = counts.get((bar.resource, action), 0) + 1
        run = TrialRun(
            seed,
            summary,
            regret(summary.task_tree, learner.resources(), truth),
            summary.learning,
            tuple((r, a, n) for (r, a), n in sorted(counts.items())),
        )
        if progress is not None:
            progress(run)
        out.append(run)
    return out, learner


def judge(
    learner: Learner, truth: Resources, min_observations: int = 20, level: float = CREDIBLE
) -> list[Judgement]:
    """The learned figures of every (resource, action) observed ``min_observations`` times or
    more, against the truth, with credible intervals at ``level``."""
    out = []
    for (resource, action), p in learner.posteriors.items():
        if p.observations < min_observations:
            continue
        true = truth.get(resource)
        if true is None:
            raise ValueError(f"the truth has no resource {resource!r}")
        c = true.capability(action)
        out.append(
            Judgement(
                resource,
                action,
                p.observations,
                c.mean_s,
                p.mean_s,
                p.duration.interval(level),
                c.p_success,
                p.p_success,
                p.success.interval(level),
            )
        )
    return out
