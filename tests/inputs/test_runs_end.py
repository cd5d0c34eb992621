"""No run that cannot end (issue 15): the four never-ending runs of the issue end with a
reason, bounded by counts -- recoveries per incident and per run, simulated time, the
attempts a capability may be expected to need -- and nothing runs on after JobAborted.

Each run is watched by a sink that fails the test past a message count, so a run that
would not end fails instead of hanging (no wall-clock time is asserted).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from edited_jobs import edited_cranfield

from symbiont.allocation.resources import read_resources
from symbiont.bus.messages import JobAborted, Message, SubtaskCompleted
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import read_scenario
from symbiont.interface.cli import main
from symbiont.job import load_job, read_job_file
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

REPO = Path(__file__).resolve().parents[2]
CRANFIELD = REPO / "examples" / "cranfield"
MESSAGE_BOUND = 20_000
"""More messages than a bounded Cranfield run sends (about 1,000 when it completes, a few
thousand with its recoveries): past it, the run is taken not to end."""


class _Bounded:
    def __init__(self) -> None:
        self.messages: list[Message] = []

    def __call__(self, m: Message) -> None:
        self.messages.append(m)
        if len(self.messages) > MESSAGE_BOUND:
            raise AssertionError(f"the run sent more than {MESSAGE_BOUND} messages: no end")


def _run(folder: Path, tmp_path: Path, watch: _Bounded) -> RunSummary:
    """A monitored run of the job in ``folder``, as ``symbiont run`` makes it."""
    job = load_job(read_job_file(folder))
    assert job.inputs.resources and job.inputs.sensors and job.inputs.recovery
    model = read_sensor_model(job.inputs.sensors)
    fixes = read_plan_fixes(job.inputs.recovery, job.problem.types, job.problem.rules)
    monitoring = Monitoring(model, fixes, MonitorOptions(planner="search"))
    resources = read_resources(job.inputs.resources)
    return run_job(job, resources, runs=tmp_path / "runs", monitoring=monitoring, watch=watch)


NEVER_ENDING = {
    # a grasp can never be confirmed: the gripper reads 0 wide whatever it holds
    "simulate-0": ("sensors.toml", 'value = "width(*object)"', "value = 0"),
    # the Lever is thinner than any reading can tell from closed
    "width-1e-21": ("sensors.toml", "Lever = 2.5", "Lever = 1e-21"),
    # the tactile sensor follows a condition no rule knows: it never reads 1
    "simulate-unknown-condition": ("sensors.toml", 'when = "Grasped(-)"', 'when = "Graspd(-)"'),
}


@pytest.mark.parametrize("name", sorted(NEVER_ENDING))
def test_a_sensor_model_that_never_confirms_a_grasp_ends_the_run_with_a_reason(
    name: str, tmp_path: Path
) -> None:
    file, old, new = NEVER_ENDING[name]
    watch = _Bounded()
    summary = _run(edited_cranfield(tmp_path, file, old, new), tmp_path, watch=watch)
    assert not summary.completed
    assert "gave up after" in summary.reason
    # recoveries: at most 5 in a row (the fix's own Move_Arm completing does not reset the
    # count) and at most 3 + N/10 in the run
    subtasks = 85  # Cranfield's task tree (Find + Move_Arm grouped)
    assert len(summary.incidents) <= 3 + subtasks // 10 + 1
    # JobAborted ends the run: no message after it
    aborted = [i for i, m in enumerate(watch.messages) if isinstance(m, JobAborted)]
    assert aborted and aborted[0] == len(watch.messages) - 1


def test_a_must_do_action_of_p_success_1e_9_is_refused_at_allocation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old = "Complete_Assembly = { mean_s = 15.0, spread_s = 5.0, p_success = 0.99 }"
    new = "Complete_Assembly = { mean_s = 15.0, spread_s = 5.0, p_success = 1e-9 }"
    job = edited_cranfield(tmp_path, "resources.toml", old, new)
    for argv in (
        ["allocate", str(job)],
        ["run", str(job), "--approve", "--runs", str(tmp_path / "runs")],
    ):
        assert main(argv) == 1
        err = [
            line
            for line in capsys.readouterr().err.strip().splitlines()
            if not line.startswith("capabilities: ")  # which ones the run uses (issue 14)
        ]
        assert len(err) == 1
        assert err[0].startswith("symbiont: refused: subtask 85 (Complete_Assembly(Benchmark))")
        assert "1e+09 attempts expected per success, more than 50" in err[0]


def test_a_capability_of_50_expected_attempts_is_still_allowed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old = "Complete_Assembly = { mean_s = 15.0, spread_s = 5.0, p_success = 0.99 }"
    new = "Complete_Assembly = { mean_s = 15.0, spread_s = 5.0, p_success = 0.02 }"
    assert main(["allocate", str(edited_cranfield(tmp_path, "resources.toml", old, new))]) == 0


def test_simulated_time_is_bounded_by_20_times_the_expected_makespan(tmp_path: Path) -> None:
    """A robot 1,000 times slower than its capability says, unmonitored: nothing notices the
    overrun, and the run ends at the time bound with the reason."""
    scenario = tmp_path / "slow.toml"
    scenario.write_text('[[faults]]\nkind = "slow"\nresource = "robot"\nfactor = 1000.0\n')
    watch = _Bounded()
    job = load_job(read_job_file(CRANFIELD))
    assert job.inputs.resources and job.inputs.sensors
    model = read_sensor_model(job.inputs.sensors)
    # the scenario's slow fault needs the fault injector, which runs with the Monitor; a
    # time tolerance past the bound keeps the Monitor from noticing the overrun
    options = MonitorOptions(planner="search", time_tolerance=1e6)
    monitoring = Monitoring(model, None, options, read_scenario(scenario))
    summary = run_job(
        job,
        read_resources(job.inputs.resources),
        runs=tmp_path / "runs",
        monitoring=monitoring,
        watch=watch,
    )
    assert not summary.completed
    assert "simulated time passed 20 times the expected makespan" in summary.reason
    assert summary.makespan_s <= 20 * summary.expected_makespan_s * 1.0001
    assert isinstance(watch.messages[-1], JobAborted)
    assert any(isinstance(m, SubtaskCompleted) for m in watch.messages)
