"""The web page as the human interface of a run (``symbiont run --web``).

``WebInterface`` puts the pieces together for ``run_command``: the ``Hub`` (every bus
message to every browser, and control), the ``WebServer`` (Starlette on uvicorn, on a
thread of its own), the run's ``Inbox`` and the ``WebHuman`` that answers the run from the
page. It needs the ``web`` extra (``pip install 'symbiont[web]'``), imported only here.
"""

from __future__ import annotations

import os
import secrets
import threading
from typing import Any

from symbiont.bus.clock import Clock
from symbiont.execution.cell import Inbox
from symbiont.interface.web.hub import Hub
from symbiont.interface.web.human import WebHuman


class WebInterface:
    """One run's web page: its server, its hub and the person's answers."""

    def __init__(
        self,
        *,
        host: str,
        port: int,
        token: str | None,
        clock: Clock,
        live: bool,
        config: dict[str, Any],
        resources: tuple[str, ...],
        bench: bool = False,
    ) -> None:
        # without the web extra: ModuleNotFoundError, which the CLI reports (exit 3)
        from symbiont.interface.web.server import WebServer, is_loopback

        token = token or os.environ.get("SYMBIONT_TOKEN") or None
        if token is None and not is_loopback(host):
            token = secrets.token_urlsafe(24)
        self.inbox = Inbox()
        self.hub = Hub(config, bench=bench)
        self.human = WebHuman(self.inbox, clock, self.hub, live, resources)
        self.server = WebServer(self.hub, host, port, token)

    def start(self) -> str:
        """Serve; the page's URL (with the token, when there is one)."""
        self.server.start()  # OSError: the port is taken, the host not ours (exit 3)
        return self.server.url

    def finish(self, summary: dict[str, Any], files: dict[str, str]) -> None:
        self.hub.files = files
        self.hub.finish(summary)

    def wait_closed(self, stop: threading.Event | None = None) -> None:
        """Until the controlling browser closes the finished run (or Ctrl-C)."""
        while not self.hub.closed.wait(0.5):
            if stop is not None and stop.is_set():
                return

    def stop(self) -> None:
        self.server.stop()
        self.hub.stop()
