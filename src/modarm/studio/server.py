"""The studio's HTTP server: one page and a JSON API on 127.0.0.1, guarded.

Built on the standard library's :class:`http.server.ThreadingHTTPServer`, bound
to ``127.0.0.1`` on a free port. Every request passes the Host and Origin
checks of :mod:`modarm.studio.security`; the page (``GET /?token=...``) and
every ``/api/`` request need the start-up token (the page sends it in the
``X-Modarm-Token`` header); ``POST`` bodies must be JSON. A refused or bad
request is answered with a 4xx status and ``{"error": <class>, "message": ...}``
and changes nothing (:mod:`modarm.studio.session`);
an unexpected failure with 500 and a one-line message (the traceback goes to the
server's stderr only).

API (``GET`` reads, ``POST`` changes state):

=========================  ==========================================================
``GET /api/state``         the draft, free connectors, joints, choices
``GET /api/library``       the module sets and their modules
``GET /api/scene``         the Meshcat commands of the current view
``GET /api/job``           the simulation's progress
``GET /api/files``         the assemblies that can be opened
``POST /api/new``          an empty world (name, set, base pose, gravity)
``POST /api/settings``     name, base pose, gravity changed in place
``POST /api/options``      the mates of a module on a free connector
``POST /api/attach``       mate a module; ``/api/undo``, ``/api/redo``
``POST /api/candidate``    draw a mate before committing it; ``/api/clear_candidate``
``POST /api/instance``     what an instance may become (twists, replacements)
``POST /api/delete``       remove an instance and what hangs from it
``POST /api/retwist``      change an instance's twist; ``/api/replace`` its module
``POST /api/open``         open an assembly (file in the readable folders, shipped name)
``POST /api/save``         save YAML or URDF (output folder only; 409 if it exists and
                           ``overwrite`` is not set)
``POST /api/pose``         joint sliders -> Meshcat commands
``POST /api/verify``       the verify table
``POST /api/simulate``     start a run; ``/api/replay`` its replay scene; ``GET /api/run``
                           its summary, metrics and plotted series
``POST /api/export``       the offline HTML replay (output folder only)
=========================  ==========================================================
"""

from __future__ import annotations

import json
import sys
import threading
import traceback
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

from modarm.errors import FileExistsRefusedError, ModarmError
from modarm.studio.security import (
    LOOPBACK,
    TOKEN_HEADER,
    RequestRefused,
    check_host,
    check_origin,
    check_token,
    new_token,
)
from modarm.studio.session import StudioSession

MAX_BODY = 1 << 20  # 1 MiB
#: Cache-Control of meshcat's viewer bundle (everything else: no-store).
STATIC_CACHE = "private, max-age=86400"
_STATIC = Path(__file__).with_name("static")


class StudioServer(ThreadingHTTPServer):
    """The studio's server: a session, a token and the port it listens on."""

    daemon_threads = True

    def __init__(self, session: StudioSession, port: int = 0, token: str | None = None) -> None:
        super().__init__((LOOPBACK, port), StudioHandler)
        self.session = session
        self.token = token or new_token()

    @property
    def port(self) -> int:
        return self.server_address[1]

    @property
    def url(self) -> str:
        """The page's URL, token included."""
        return f"http://{LOOPBACK}:{self.port}/?token={self.token}"

    def start_thread(self) -> threading.Thread:
        """Serve in a daemon thread (tests, embedding); stop with :meth:`shutdown`."""
        thread = threading.Thread(target=self.serve_forever, daemon=True, name="modarm-studio")
        thread.start()
        return thread


#: The page's scripts, in the order they are inlined (each defines what the next ones use).
SCRIPTS = (
    "studio_core.js",
    "studio_build.js",
    "studio_files.js",
    "studio_run.js",
    "studio_replay.js",
    "studio.js",
)


def _page(token: str) -> bytes:
    from modarm.viewer.legend import LEGEND_JS

    html = (_STATIC / "studio.html").read_text(encoding="utf-8")
    js = "\n".join((_STATIC / name).read_text(encoding="utf-8") for name in SCRIPTS)
    return (
        html.replace("/*LEGEND_JS*/", LEGEND_JS)
        .replace("/*STUDIO_JS*/", js)
        .replace("__TOKEN__", json.dumps(token))
        .encode("utf-8")
    )


class StudioHandler(BaseHTTPRequestHandler):
    """Routes and checks; see the module docstring."""

    server: StudioServer
    protocol_version = "HTTP/1.1"

    # --- plumbing ------------------------------------------------------------------------

    def log_message(self, format, *args) -> None:  # noqa: A002 - http.server's signature
        pass  # quiet: the studio prints its URL and errors only

    def _send(self, status: int, body: bytes, content_type: str, cache: str = "no-store") -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", cache)
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("X-Frame-Options", "DENY")
        self.send_header("Referrer-Policy", "no-referrer")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, data) -> None:
        self._send(status, json.dumps(data).encode("utf-8"), "application/json")

    def _error(self, status: int, err: BaseException | str) -> None:
        if isinstance(err, BaseException):
            self._json(status, {"error": type(err).__name__, "message": str(err)})
        else:
            self._json(status, {"error": "RequestRefused", "message": err})

    def _body(self) -> dict:
        ctype = (self.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            raise RequestRefused(415, "POST bodies must be application/json")
        try:
            length = int(self.headers.get("Content-Length") or 0)
        except ValueError as err:
            raise RequestRefused(400, "bad Content-Length") from err
        if length > MAX_BODY:
            raise RequestRefused(413, f"request body over {MAX_BODY} bytes")
        try:
            data = json.loads(self.rfile.read(length) or b"{}")
        except ValueError as err:
            raise RequestRefused(400, f"the body is not JSON: {err}") from err
        if not isinstance(data, dict):
            raise RequestRefused(400, "the body must be a JSON object")
        return data

    def _checks(self) -> tuple[str, dict]:
        check_host(self.headers.get("Host"), self.server.port)
        check_origin(self.headers.get("Origin"), self.server.port)
        url = urlsplit(self.path)
        return url.path, parse_qs(url.query)

    def _handle(self, method: str) -> None:
        try:
            path, query = self._checks()
            if method == "GET" and path == "/":
                check_token((query.get("token") or [None])[0], self.server.token)
                self._send(200, _page(self.server.token), "text/html; charset=utf-8")
                return
            if method == "GET" and path == "/static/meshcat.js":
                from modarm.viewer.html import viewer_javascript

                # meshcat's own bundle (public, fixed per install): cached by the browser
                body = viewer_javascript().encode("utf-8")
                self._send(200, body, "text/javascript", cache=STATIC_CACHE)
                return
            if not path.startswith("/api/"):
                raise RequestRefused(404, f"no such page '{path}'")
            check_token(self.headers.get(TOKEN_HEADER), self.server.token)
            routes = _GET if method == "GET" else _POST
            route = routes.get(path[len("/api/") :])
            if route is None:
                valid = ", ".join(f"/api/{r}" for r in routes)
                raise RequestRefused(
                    404 if method == "GET" else 405, f"no {method} {path}; {valid}"
                )
            body = self._body() if method == "POST" else {}
            self._json(200, route(self.server.session, body))
        except RequestRefused as err:
            self._error(err.status, err)
        except FileExistsRefusedError as err:
            self._error(HTTPStatus.CONFLICT, err)
        except ModarmError as err:
            self._error(HTTPStatus.UNPROCESSABLE_ENTITY, err)
        except (KeyError, TypeError, ValueError) as err:
            self._error(400, f"bad request: {type(err).__name__}: {err}")
        except Exception as err:  # noqa: BLE001 - a message for the page, the traceback to stderr
            traceback.print_exc(file=sys.stderr)
            self._error(500, f"internal error ({type(err).__name__}); see the studio's terminal")

    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        self._handle("GET")

    def do_POST(self) -> None:  # noqa: N802 - http.server's name
        self._handle("POST")

    def do_PUT(self) -> None:  # noqa: N802
        self._error(405, "method not allowed")

    do_DELETE = do_PATCH = do_OPTIONS = do_PUT


# --- routes: (session, body) -> JSON ------------------------------------------------------


def _name(body: dict) -> str:
    """The file name a save or export asks for (``name``, or ``path`` as older pages send)."""
    return str(body.get("name", body.get("path", "")))


def _with_state(action):
    """A state-changing route: its answer is the new state and the scene to draw."""

    def route(session, body):
        extra = action(session, body)
        out = {"state": session.state(), "commands": session.scene_commands()}
        return out | (extra or {})

    return route


def _run_options(body: dict) -> dict:
    """The run's options: ``options`` (the page's form), or the top-level keys."""
    options = body.get("options", body)
    if not isinstance(options, dict):
        raise RequestRefused(400, "'options' must be a JSON object")
    return {k: v for k, v in options.items() if k != "q_sliders"}


_GET = {
    "state": lambda s, b: s.state(),
    "library": lambda s, b: {"sets": s.library_summary()},
    "scene": lambda s, b: {"commands": s.scene_commands()},
    "job": lambda s, b: s.job_status(),
    "files": lambda s, b: {"files": s.files.listing(), "out_dir": str(s.out_dir)},
    "run": lambda s, b: s.run_summary(),
}

_POST = {
    "new": _with_state(
        lambda s, b: s.new(
            name=str(b.get("name", "studio_robot")),
            set_name=str(b.get("set", s.draft.set_name)),
            base_xyz=b.get("base_xyz", [0, 0, 0]),
            base_rpy_deg=b.get("base_rpy_deg", [0, 0, 0]),
            gravity=b.get("gravity", [0, 0, -9.81]),
        )
    ),
    "settings": _with_state(
        lambda s, b: s.settings(
            name=str(b.get("name", s.draft.name)),
            base_xyz=b.get("base_xyz", list(s.draft.base.xyz)),
            base_rpy_deg=b.get("base_rpy_deg", [0, 0, 0]),
            gravity=b.get("gravity", list(s.draft.gravity)),
        )
    ),
    "options": lambda s, b: s.options(str(b["parent"]), str(b["module"])),
    "attach": _with_state(
        lambda s, b: s.attach(
            module=b["module"],
            connector=b["connector"],
            twist_deg=b["twist_deg"],
            parent=b["parent"],
            name=b.get("name"),
        )
    ),
    "candidate": lambda s, b: {
        "commands": s.candidate(
            module=b["module"],
            connector=b["connector"],
            twist_deg=b["twist_deg"],
            parent=b["parent"],
            name=b.get("name"),
        )
    },
    "clear_candidate": lambda s, b: {"commands": s.clear_candidate()},
    "select": lambda s, b: {"selected": s.select(str(b["key"]))},
    "instance": lambda s, b: s.instance_choices(str(b["name"])),
    "delete": _with_state(lambda s, b: s.delete(str(b["name"]))),
    "retwist": _with_state(lambda s, b: s.retwist(str(b["name"]), b["twist_deg"])),
    "replace": _with_state(
        lambda s, b: s.replace(str(b["name"]), str(b["module"]), str(b["connector"]))
    ),
    "undo": _with_state(lambda s, b: s.undo()),
    "redo": _with_state(lambda s, b: s.redo()),
    "open": _with_state(lambda s, b: {"path": str(s.open(str(b.get("path", ""))))}),
    "save": lambda s, b: {
        "path": str(
            s.save(_name(b), str(b.get("format", "yaml")), overwrite=bool(b.get("overwrite")))
        ),
        "state": s.state(),
    },
    "pose": lambda s, b: {"commands": s.pose(b["q"])},
    "verify": lambda s, b: {"table": s.verify()},
    "simulate": lambda s, b: s.simulate(_run_options(b), q_sliders=b.get("q_sliders")),
    "replay": lambda s, b: s.replay(),
    "export": lambda s, b: {
        "path": str(s.export_html(_name(b), overwrite=bool(b.get("overwrite"))))
    },
}
