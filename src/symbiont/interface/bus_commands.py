"""``symbiont schema`` and ``symbiont serve``: the messages, and modules as processes.

    symbiont schema [-o FILE]
    symbiont serve robot JOB --bus zenoh [--connect ENDPOINT] [--seed N]

Prints the schema that ``docs/messages.schema.json`` holds: what a robot or sensor driver
written in any language must send and may receive.
"""

from __future__ import annotations

import argparse
import sys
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


SERVABLE = ("robot", "human", "sensors", "monitor")
"""The modules ``serve`` runs alone today: the resources of the simulated cell, its sensor
suite (pushing its readings) and the Automated Monitor (on those readings)."""


def add_serve_command(sub: Any, arguments: bool = True) -> None:
    """Add ``serve MODULE JOB``: one module of the cell in a process of its own (issue 11)."""
    serve = sub.add_parser(
        "serve", help="run one module of the cell as its own process on Zenoh (serve robot JOB)"
    )
    if not arguments:
        return
    from symbiont.interface.bus_args import add_bus_arguments
    from symbiont.interface.job_args import add_job_arguments

    serve.add_argument("module", choices=SERVABLE, help="the module to run")
    add_job_arguments(serve)
    serve.add_argument("--resources", help="resources file (default: the job's)")
    serve.add_argument("--seed", type=int, default=0, help="the run's random seed")
    add_bus_arguments(serve, default="zenoh")


def run_serve(args: argparse.Namespace) -> int:

    from symbiont.allocation.resources import read_resources
    from symbiont.exitcodes import ExitCode
    from symbiont.interface.bus_args import open_bus
    from symbiont.interface.job_args import job_from_args, resources_file

    if args.bus != "zenoh":
        print("symbiont: serve needs --bus zenoh", file=sys.stderr)
        return ExitCode.BAD_INPUT
    if not args.connect and not args.listen:
        args.connect = ["tcp/127.0.0.1:7447"]  # the run's default endpoint; listen nowhere
    job = job_from_args(args)
    if args.module in ("sensors", "monitor"):
        from symbiont.errors import JobFileError
        from symbiont.monitoring.sensors import read_sensor_model

        if job.inputs.sensors is None:
            raise JobFileError(str(job.inputs.rules or "job"), 1, 1, "expected a sensors file")
        model = read_sensor_model(job.inputs.sensors)
    if args.module != "sensors":
        resources = read_resources(resources_file(args, job))
    # a module that must hear the other served modules is a client the run routes for
    client = args.module in ("sensors", "monitor") and not args.listen
    bus = open_bus(args, job.name, client=client)
    if bus is None:
        return ExitCode.ENVIRONMENT
    from symbiont.execution.serve import serve_monitor, serve_resource, serve_sensors

    with bus:
        if args.module == "sensors":
            ended = serve_sensors(bus, model, args.seed, say=print)
        elif args.module == "monitor":
            from symbiont.recovery.fixes import PlanFixes, read_plan_fixes

            fixes = PlanFixes()
            if job.inputs.recovery is not None:
                fixes = read_plan_fixes(job.inputs.recovery, job.problem.types, job.problem.rules)
            ended = serve_monitor(bus, job, resources, model, fixes, say=print)
        else:
            ended = serve_resource(bus, resources, args.module, args.seed, say=print)
        print(ended, flush=True)
    return ExitCode.OK
