"""The simulated cell as a process of its own: ``symbiont serve cell`` (issue 11, settled).

The cell is one module -- the true world, the seeded draws, the fault injection -- and the
robot and the sensors act and read through it, wherever it runs. With the same job,
scenario and seed, the run whose cell is served (alone, or beside a served robot and a
served sensor suite) ends as the in-process run: the same world model and true world, the
same subtasks completed in the same order by the same resources, the same faults and the
same decisions. Real subprocesses on loopback Zenoh.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_external_robot import JOB, RESOURCES, SEED, beside, monitoring, serve
from test_same_run import DROP, outcome

from symbiont.bus.log import read_events
from symbiont.bus.messages import CellChanged, FaultInjected, RunStarted, SensorReading
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.run import run_job
from symbiont.execution.scenario import Scenario, read_scenario

AGREE = ("completed", "reason", "world_model", "true_world", "bars", "decisions", "faults")
"""What the runs agree on (the times too, fault-free: pushed readings change no decision)."""


@pytest.mark.parametrize("scenario", ["fault-free", "drop-lever"])
@pytest.mark.parametrize(
    "external", [("cell",), ("cell", "robot", "sensors")], ids=["cell", "cell+robot+sensors"]
)
def test_the_run_with_a_served_cell_is_the_in_process_run(
    scenario: str, external: tuple[str, ...], tmp_path: Path
) -> None:
    chosen = read_scenario(DROP) if scenario == "drop-lever" else Scenario()
    local = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring(chosen))
    endpoint = free_endpoint()
    faults = ("--scenario", str(DROP)) if scenario == "drop-lever" else ()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve("cell", endpoint, *faults)]
        started += [serve(m, endpoint) for m in external if m != "cell"]
        s, outs = beside(
            bus, started, external, seed=SEED, runs=tmp_path / "out", monitoring=monitoring(chosen)
        )
    assert local.completed, local.reason
    mine, theirs = outcome(s), outcome(local)
    for key in (*AGREE, *(("times",) if scenario == "fault-free" else ())):
        assert mine[key] == theirs[key], key
    if scenario == "drop-lever":
        assert [i.decision for i in s.incidents] == ["replan"]
        assert [f.kind for f in s.faults] == ["drop"]
    assert all("job completed" in out for out in outs), outs
    alone = external == ("cell",)
    assert ("cell: playing human, robot, sensors" if alone else "cell: playing human") in outs[0]
    assert s.log is not None
    events = read_events(s.log)
    header = events[0]
    assert isinstance(header, RunStarted)
    run_modules = header.processes[0].modules
    assert not {"cell", "robot", "sensors"} & set(run_modules) and "executive" in run_modules
    readings = {m.sender for m in events if isinstance(m, SensorReading)}
    assert readings == {"sensors"}
    changes = [m for m in events if isinstance(m, CellChanged)]
    assert changes and {m.cause for m in changes} == (
        {"effects", "drop"} if scenario == "drop-lever" else {"effects"}
    )
    if scenario == "drop-lever":
        drop = next(m for m in events if isinstance(m, FaultInjected))
        assert any(c.cause == "drop" and c.time_s == drop.time_s for c in changes)


def test_serve_lists_its_modules_and_refuses_bad_input_in_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from symbiont.interface.cli import main

    with pytest.raises(SystemExit):
        main(["serve", "--help"])
    shown = capsys.readouterr().out
    assert "{cell,robot,human,sensors,monitor,planner,allocator,executive}" in shown
    job = str(DROP.parents[1])
    assert main(["serve", "robot", job, "--scenario", str(DROP)]) == 2
    assert capsys.readouterr().err == (
        "symbiont: --scenario is for serve cell (the faults it injects) and serve human (its"
        " scripted answers)\n"
    )
    missing = tmp_path / "none.toml"
    assert main(["serve", "cell", job, "--scenario", str(missing)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"{missing}:1:1: expected a file, found none at this path"
    ]
