"""The transport options of ``symbiont run`` and ``symbiont serve`` (issue 11, Section 4).

--bus {in-process,zenoh}   the modules on one in-process bus (default), or on Zenoh
--cell NAME                the cell's key prefix, ``symbiont/NAME/...`` (default: the job's)
--listen ENDPOINT          where this process listens (default tcp/127.0.0.1:7447)
--connect ENDPOINT         a Zenoh peer or router to connect to (repeatable)
"""

from __future__ import annotations

import argparse
import re
import sys
from typing import Any

WAIT_DEFAULT_S = 60.0
"""How long a run waits for its external modules to announce themselves (``--wait``)."""


def add_bus_arguments(p: argparse.ArgumentParser, default: str = "in-process") -> None:
    p.add_argument(
        "--bus",
        choices=("in-process", "zenoh"),
        default=default,
        help="the modules' transport: one in-process bus, or Zenoh (across processes)",
    )
    p.add_argument("--cell", help="the cell's name in the key expressions (default: the job's)")
    p.add_argument(
        "--listen",
        action="append",
        metavar="ENDPOINT",
        help="Zenoh endpoint to listen on (default tcp/127.0.0.1:7447; repeatable)",
    )
    p.add_argument(
        "--connect",
        action="append",
        metavar="ENDPOINT",
        help="Zenoh endpoint to connect to (repeatable); with it nothing listens unless --listen",
    )


def add_external_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--external",
        default="",
        metavar="MODULES",
        help="modules run by other processes (symbiont serve robot ...), comma-separated",
    )
    p.add_argument(
        "--wait",
        type=float,
        default=WAIT_DEFAULT_S,
        metavar="SECONDS",
        help="how long to wait for the external modules to announce themselves (60)",
    )


def wait_for_modules(
    bus: Any,
    modules: tuple[str, ...],
    seconds: float,
    job: str,
    extra: dict[str, str] | None = None,
) -> bool:
    """Wait until ``modules`` have announced themselves on ``bus``; say what is awaited and
    how to start each (``extra``: more of a module's command line, ``--scenario F``)."""
    import time

    missing = set(modules) - bus.present()
    if not missing:
        return True
    where = ", ".join(bus.listen) or ", ".join(bus.connect)
    print(
        f"symbiont: waiting up to {seconds:g} s for {', '.join(sorted(missing))} on cell"
        f" {bus.cell!r}; start {'it' if len(missing) == 1 else 'them'} with: "
        + "; ".join(
            f"symbiont serve {m} JOB --bus zenoh --cell {bus.cell} --connect {where}"
            + (extra or {}).get(m, "")
            for m in sorted(missing)
        ),
        file=sys.stderr,
        flush=True,
    )
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        bus.wait(0.1)
        if not set(modules) - bus.present():
            print(f"symbiont: {', '.join(modules)} joined; running {job}", file=sys.stderr)
            return True
    missing = set(modules) - bus.present()
    print(
        f"symbiont: {', '.join(sorted(missing))} did not announce itself within {seconds:g} s",
        file=sys.stderr,
    )
    return False


def cell_name(args: argparse.Namespace, job: str) -> str:
    """``--cell``, or the job's name made into one key chunk."""
    return args.cell or re.sub(r"[^A-Za-z0-9_.-]+", "_", job).strip("._") or "cell"


def open_bus(args: argparse.Namespace, job: str, client: bool = False) -> Any:
    """The transport the options ask for; ``None`` (after saying why) if it cannot open.

    ``client``: a Zenoh client that the process it connects to routes for (``zenoh_config``).

    The result is a context manager that closes the transport.
    """
    if args.bus != "zenoh":
        from symbiont.bus.bus import InProcessBus

        return InProcessBus()
    from symbiont.bus.errors import BusError
    from symbiont.bus.zenoh import DEFAULT_ENDPOINT, ZenohBus

    listen = args.listen or ([] if args.connect else [DEFAULT_ENDPOINT])
    try:
        return ZenohBus(
            cell_name(args, job), listen=listen, connect=args.connect or [], client=client
        )
    except BusError as e:
        print(f"symbiont: {e}", file=sys.stderr)
        return None
