"""``symbiont schema`` and ``symbiont serve``: the messages, and modules as processes.

    symbiont schema [-o FILE]
    symbiont serve MODULE JOB --bus zenoh [--connect ENDPOINT] [--cell NAME] [--seed N]
    symbiont serve human JOB --bus zenoh [--decide {ask,script,web}] [--approve]
                         [--scenario F] [--web [--host H] [--port N] [--token T]]

Prints the schema that ``docs/messages.schema.json`` holds: what a robot or sensor driver
written in any language must send and may receive.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any


def add_schema_command(sub: Any, arguments: bool = True) -> None:
    """Add ``schema``; its arguments only if asked (``symbiont.interface.cli.build_parser``)."""
    schema = sub.add_parser(
        "schema", help="print the JSON Schema of every message the modules exchange"
    )
    if arguments:
        schema.add_argument("-o", "--output", help="write the schema to this file instead")


def run_schema(args: argparse.Namespace) -> int:
    from symbiont.bus.messages import schema_json

    text = schema_json()
    if args.output is None:
        sys.stdout.write(text)
    else:
        with open(args.output, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    return 0


SERVABLE = ("cell", "robot", "human", "sensors", "monitor", "planner", "allocator", "executive")
"""The modules ``serve`` runs alone: the simulated cell (its true world, faults and the
resources and sensors no other process plays), its robot, its sensor suite (pushing its
readings), the human interface (approval and the Monitor's questions: at the terminal, the
web page or by the scenario's script), the Automated Monitor (on the pushed readings), the
Job Planner, the DTA and the executive (which owns the clock: ``symbiont run --external
executive`` follows it). The simulated human resource is the cell's (or the run's)."""


def add_serve_command(sub: Any, arguments: bool = True) -> None:
    """Add ``serve MODULE JOB``: one module of the run in a process of its own (issue 11)."""
    serve = sub.add_parser(
        "serve",
        help="run one module (cell, robot, sensors, human, monitor, planner, allocator,"
        " executive) as its own process on Zenoh",
    )
    if not arguments:
        return
    from symbiont.interface.bus_args import add_bus_arguments
    from symbiont.interface.job_args import add_job_arguments

    serve.add_argument("module", choices=SERVABLE, help="the module to run")
    add_job_arguments(serve)
    serve.add_argument("--resources", help="resources file (default: the job's)")
    serve.add_argument("--seed", type=int, default=0, help="the run's random seed")
    serve.add_argument(
        "--scenario",
        type=Path,
        help="serve cell: the faults to inject (the run's --scenario); serve human: its"
        " scripted answers",
    )
    serve.add_argument(
        "--policy", default="", help="serve allocator, executive: the allocation policy"
    )
    add_bus_arguments(serve, default="zenoh")
    from symbiont.interface.run_command import add_page_arguments

    serve.add_argument(
        "--decide",
        choices=("ask", "script", "web"),
        help="serve human: who answers the Monitor -- the person at this terminal, the"
        " scenario's script, or the web page (default: web with --web, script with"
        " --scenario, else ask); the approval is asked at the page with --web, at the"
        " terminal with ask, and given as proposed with script or --approve",
    )
    serve.add_argument(
        "--approve", action="store_true", help="serve human: approve the allocation as proposed"
    )
    add_page_arguments(serve)


def run_serve(args: argparse.Namespace) -> int:
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.bus_args import open_bus
    from symbiont.interface.job_args import job_from_args

    if args.bus != "zenoh":
        print("symbiont: serve needs --bus zenoh", file=sys.stderr)
        return ExitCode.BAD_INPUT
    if args.scenario is not None and args.module not in ("cell", "human"):
        print("symbiont: --scenario is for serve cell (the faults it injects) and serve human"
              " (its scripted answers)", file=sys.stderr)  # fmt: skip
        return ExitCode.BAD_INPUT
    if args.module != "human":
        given = [f for f, on in (("--decide", args.decide), ("--approve", args.approve),
                 ("--web", args.web)) if on]  # fmt: skip
        if given:
            print(f"symbiont: {given[0]} is for serve human", file=sys.stderr)
            return ExitCode.BAD_INPUT
    if not args.connect and not args.listen:
        args.connect = ["tcp/127.0.0.1:7447"]  # the run's default endpoint; listen nowhere
    job = job_from_args(args)
    module = _module(args, job)  # every input read before the bus opens: bad input first
    # a module that must hear the other served modules is a client the run routes for
    client = args.module in ("cell", "sensors", "monitor", "executive", "human")
    client = client and not args.listen
    bus = open_bus(args, job.name, client=client)
    if bus is None:
        return ExitCode.ENVIRONMENT
    with bus:
        print(module(bus), flush=True)
    return ExitCode.OK


def _human(args: argparse.Namespace, job: Any) -> Callable[[Any], str]:
    """``serve human``: the human interface with the answers ``--decide`` names."""
    from symbiont.allocation.resources import read_resources
    from symbiont.errors import InputError
    from symbiont.execution import serve
    from symbiont.execution.modules import approve_all
    from symbiont.execution.scenario import Scenario, ScriptedHuman, read_scenario
    from symbiont.interface.job_args import resources_file
    from symbiont.interface.run_command import check_page_flags

    check_page_flags(args)
    decide = args.decide or ("web" if args.web else "script" if args.scenario else "ask")
    if decide == "web" and not args.web:
        raise InputError("--decide", 1, 1, "--decide web needs --web")
    scenario = read_scenario(args.scenario) if args.scenario else Scenario()
    if args.web:
        names = read_resources(resources_file(args, job)).names
        return _page(args, job, names, decide, ScriptedHuman(scenario))
    if decide == "script":
        return lambda bus: serve.serve_human(
            bus, approve_all, ScriptedHuman(scenario), "script", say=print
        )
    from rich.console import Console

    from symbiont.interface.decide import TerminalHuman
    from symbiont.interface.terminal import terminal_approver

    console = Console(highlight=False)
    approver = approve_all if args.approve else terminal_approver(console)
    return lambda bus: serve.serve_human(bus, approver, TerminalHuman(console), say=print)


def _page(
    args: argparse.Namespace, job: Any, resources: tuple[str, ...], decide: str, script: Any
) -> Callable[[Any], str]:
    """``serve human --web``: the page approves (unless ``--approve``) and, with ``--decide
    web``, answers the Monitor (``ask``: the terminal does, ``script``: ``script`` does);
    its server is stopped when the job ends."""
    from symbiont.bus.clock import VirtualClock
    from symbiont.execution import serve
    from symbiont.execution.modules import approve_all
    from symbiont.interface.web import WebInterface

    config = {
        "job": job.name, "human_web": False, "person": "", "resources": list(resources),
        "approve": bool(args.approve), "decide": decide,
    }  # fmt: skip
    clock = VirtualClock()
    web = WebInterface(
        host=args.host, port=args.port, token=args.token, clock=clock, live=False,
        config=config, resources=resources,
    )  # fmt: skip
    human = web.human
    approver = approve_all if args.approve else human.approve
    decider, by = human.decide, "human"
    if decide == "script":
        decider, by = script, "script"
    elif decide == "ask":
        from rich.console import Console

        from symbiont.interface.decide import TerminalHuman

        decider = TerminalHuman(Console(highlight=False))

    def module(bus: Any) -> str:
        print(f"web: {web.start()}", flush=True)
        try:
            return serve.serve_human(
                bus, approver, decider, by, clock=clock, attach=human.attach, say=print
            )
        finally:
            web.stop()

    return module


def _module(args: argparse.Namespace, job: Any) -> Callable[[Any], str]:
    """The served module, as a function of the bus that serves it until the job ends."""
    from symbiont.allocation.resources import read_resources
    from symbiont.errors import JobFileError
    from symbiont.execution import serve
    from symbiont.interface.job_args import resources_file
    from symbiont.monitoring.sensors import read_sensor_model

    name, seed = args.module, args.seed
    if name == "human":
        return _human(args, job)
    if name == "planner":
        return lambda bus: serve.serve_planner(bus, job, say=print)
    sensors = job.inputs.sensors
    if sensors is None and name in ("sensors", "monitor"):
        raise JobFileError(str(job.inputs.rules or "job"), 1, 1, "expected a sensors file")
    model = read_sensor_model(sensors) if sensors is not None else None
    if name == "sensors":
        assert model is not None
        drawn = None  # without the job's resources, its noise is drawn from the seed alone
        if job.inputs.resources is not None or args.resources is not None:
            drawn = read_resources(resources_file(args, job))
        return lambda bus: serve.serve_sensors(bus, model, seed, resources=drawn, say=print)
    resources = read_resources(resources_file(args, job))
    if name == "executive":
        from symbiont.execution.remote_executive import serve_executive

        planner = job.inputs.planner or "goalstack"
        return lambda bus: serve_executive(bus, job, resources, planner=planner, policy=args.policy)
    if name == "allocator":
        return lambda bus: serve.serve_allocator(bus, resources, args.policy, say=print)
    if name == "cell":
        from symbiont.execution.scenario import Scenario, read_scenario

        if args.scenario is not None and model is None:
            raise JobFileError(str(args.scenario), 1, 1, "a scenario needs the job's sensors")
        chosen = read_scenario(args.scenario) if args.scenario else Scenario()
        return lambda bus: serve.serve_cell(bus, job, resources, model, chosen, seed, say=print)
    if name == "monitor":
        from symbiont.recovery.fixes import PlanFixes, read_plan_fixes

        assert model is not None
        fixes = PlanFixes()
        if job.inputs.recovery is not None:
            fixes = read_plan_fixes(job.inputs.recovery, job.problem.types, job.problem.rules)
        return lambda bus: serve.serve_monitor(bus, job, resources, model, fixes, say=print)
    return lambda bus: serve.serve_resource(bus, resources, name, seed, say=print)
