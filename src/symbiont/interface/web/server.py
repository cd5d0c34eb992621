"""The web server of ``symbiont run --web``: the page, its files, and one websocket a browser.

    GET /            the page (static HTML/CSS/JS shipped in the package; nothing fetched)
    GET /static/...  its script and style
    GET /files/KIND  the run's report, Gantt chart or event log, once written
    WS  /ws          every bus message as JSON, then live (readings: the throttled view of
                     ``readings.py``); the browser's actions back

Safe by default: it binds 127.0.0.1 unless told otherwise; with a token (required for any
other host, generated when not given) every request and websocket must carry it -- as
``?token=`` (then kept in a cookie), the cookie, or ``Authorization: Bearer`` -- or gets
401 (a websocket is closed). A websocket's Origin must be this server. Each browser gets a
session cookie, which ties control of the run to it (``Hub``).
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import ipaddress
import json
import secrets
import threading
import time
from http.cookies import SimpleCookie
from pathlib import Path
from urllib.parse import parse_qs

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, PlainTextResponse, Response
from starlette.routing import Route, WebSocketRoute
from starlette.types import ASGIApp, Receive, Scope, Send
from starlette.websockets import WebSocket, WebSocketDisconnect

from symbiont.interface.web.hub import Hub

STATIC = Path(__file__).parent / "static"
SESSION_COOKIE, TOKEN_COOKIE = "symbiont_session", "symbiont_token"
_STATIC_FILES = {"app.js": "text/javascript", "style.css": "text/css"}


def is_loopback(host: str) -> bool:
    """Whether ``host`` is this machine only (127.0.0.0/8, ::1, localhost)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _cookies(scope: Scope) -> dict[str, str]:
    jar: SimpleCookie = SimpleCookie()
    for name, value in scope.get("headers", ()):
        if name == b"cookie":
            with contextlib.suppress(Exception):
                jar.load(value.decode("latin-1"))
    return {k: m.value for k, m in jar.items()}


def _header(scope: Scope, wanted: bytes) -> str:
    for name, value in scope.get("headers", ()):
        if name == wanted:
            return str(value.decode("latin-1"))
    return ""


class _Guard:
    """The token on every request and websocket, and the websocket's Origin."""

    def __init__(self, app: ASGIApp, token: str | None) -> None:
        self.app, self.token = app, token

    def _authorised(self, scope: Scope) -> bool:
        if not self.token:
            return True
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        given = [*query.get("token", []), _cookies(scope).get(TOKEN_COOKIE, "")]
        auth = _header(scope, b"authorization")
        if auth.lower().startswith("bearer "):
            given.append(auth[7:].strip())
        return any(hmac.compare_digest(g.encode(), self.token.encode()) for g in given if g)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and not self._authorised(scope):
            await PlainTextResponse("401: this run needs its token", 401)(scope, receive, send)
            return
        if scope["type"] == "websocket":
            origin, host = _header(scope, b"origin"), _header(scope, b"host")
            if not self._authorised(scope) or origin not in (f"http://{host}", f"https://{host}"):
                await send({"type": "websocket.close", "code": 1008})
                return
        await self.app(scope, receive, send)


def make_app(hub: Hub, token: str | None) -> ASGIApp:
    """The ASGI application of one run's page."""

    async def page(request: Request) -> Response:
        response = FileResponse(STATIC / "index.html", media_type="text/html")
        response.headers["Cache-Control"] = "no-store"
        if SESSION_COOKIE not in request.cookies:
            response.set_cookie(SESSION_COOKIE, secrets.token_hex(16), httponly=True,
                                samesite="strict")  # fmt: skip
        given = request.query_params.get("token")
        if token and given:
            response.set_cookie(TOKEN_COOKIE, given, httponly=True, samesite="strict")
        return response

    async def static(request: Request) -> Response:
        name = request.path_params["name"]
        if name not in _STATIC_FILES:
            return PlainTextResponse("not found", 404)
        return FileResponse(STATIC / name, media_type=_STATIC_FILES[name])

    async def files(request: Request) -> Response:
        path = hub.files.get(request.path_params["kind"])
        if not path or not Path(path).is_file():
            return PlainTextResponse("not found", 404)
        return FileResponse(path)

    async def socket(ws: WebSocket) -> None:
        await ws.accept()
        session = ws.cookies.get(SESSION_COOKIE) or "anon-" + secrets.token_hex(8)
        cid, queue = hub.connect(session, asyncio.get_running_loop())

        async def pump() -> None:
            while True:
                frames = [await queue.get()]
                while not queue.empty() and len(frames) < 500:
                    frames.append(queue.get_nowait())
                await ws.send_text("[" + ",".join(frames) + "]")

        sender = asyncio.create_task(pump())
        try:
            while True:
                text = await ws.receive_text()
                try:
                    action = json.loads(text)
                except json.JSONDecodeError:
                    continue
                if isinstance(action, dict):
                    hub.act(session, action)
        except WebSocketDisconnect:
            pass
        finally:
            sender.cancel()
            hub.disconnect(cid)

    app = Starlette(
        routes=[
            Route("/", page),
            Route("/static/{name}", static),
            Route("/favicon.ico", lambda request: Response(status_code=204)),
            Route("/files/{kind}", files),
            WebSocketRoute("/ws", socket),
        ]
    )
    return _Guard(app, token)


class WebServer:
    """uvicorn serving one run's page on a thread of its own."""

    def __init__(self, hub: Hub, host: str, port: int, token: str | None) -> None:
        import uvicorn

        self.host, self.token = host, token
        config = uvicorn.Config(
            make_app(hub, token), host=host, port=port, log_level="warning",
            access_log=False, lifespan="off", ws="websockets-sansio",
        )  # fmt: skip
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, name="symbiont-web", daemon=True)
        self.port = port

    def start(self, timeout_s: float = 10.0) -> None:
        self.thread.start()
        deadline = time.monotonic() + timeout_s
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise OSError(
                    98, f"cannot serve on port {self.port} (in use?)", f"{self.host}:{self.port}"
                )
            time.sleep(0.01)
        for server in getattr(self.server, "servers", ()):
            for sock in server.sockets:
                self.port = sock.getsockname()[1]
                break

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        url = f"http://{host}:{self.port}/"
        return url + (f"?token={self.token}" if self.token else "")

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=5)
