"""Self-contained HTML export of a scene (viewer, geometry and animation inside).

The scene is built exactly as for a live server, but on a :class:`CommandRecorder`
window that keeps the msgpack-encoded Meshcat commands instead of sending them.
:func:`render_html` writes one HTML page that inlines meshcat's ``main.min.js``
and replays those commands synchronously (no ``fetch``, no WebSocket, no file
or network access), so the page plays from ``file://`` with the network off.
When the commands have run, the page sets ``window.modarm_scene_ready = true``.

:func:`live_static_html` does the same for the state a live server holds
(meshcat's ``static_html``), with the commands decoded in the page.
"""

from __future__ import annotations

import base64
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import meshcat
import umsgpack
from meshcat.servers.zmqserver import VIEWER_ROOT

from modarm.errors import ViewerError
from modarm.util.atomic import write_atomic
from modarm.viewer.legend import LEGEND_JS
from modarm.viewer.scene import SceneOptions
from modarm.viewer.show import build_scene

_FETCH_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)')

_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_js}
</script>
<script>
{legend_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var k = 0; k < raw.length; k++) {{ bytes[k] = raw.charCodeAt(k); }}
    viewer.handle_command_bytearray(bytes);
  }}
  window.modarm_command_count = commands.length;
  modarmLegend(viewer, document.body);
  window.modarm_scene_ready = true;
}})();
</script>
</body>
</html>
"""


@dataclass
class CommandRecorder:
    """A stand-in for ``meshcat.visualizer.ViewerWindow`` that records commands.

    ``meshcat.Visualizer(window=CommandRecorder())`` accepts every drawing call;
    each command is kept msgpack-encoded, in order, in :attr:`commands`.
    """

    commands: list[bytes] = field(default_factory=list)
    web_url: str = ""

    def send(self, command) -> None:
        """Record one command (anything with ``lower()``, as meshcat sends it)."""
        self.commands.append(umsgpack.packb(command.lower()))


def recording_visualizer() -> tuple[meshcat.Visualizer, CommandRecorder]:
    """A Meshcat visualizer whose commands go to a new :class:`CommandRecorder`."""
    recorder = CommandRecorder()
    return meshcat.Visualizer(window=recorder), recorder


def viewer_javascript() -> str:
    """meshcat's bundled viewer (``main.min.js``) as text."""
    return (Path(VIEWER_ROOT) / "main.min.js").read_text(encoding="utf-8")


def render_html(commands: list[bytes], title: str = "modarm") -> str:
    """A self-contained page that replays ``commands`` (msgpack bytes) in order."""
    encoded = json.dumps([base64.b64encode(c).decode("ascii") for c in commands])
    safe_title = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return _TEMPLATE.format(
        title=safe_title, viewer_js=viewer_javascript(), legend_js=LEGEND_JS, commands=encoded
    )


def live_static_html(vis: meshcat.Visualizer, title: str = "modarm") -> str:
    """The scene a live server holds (``vis.static_html()``) as a self-contained page.

    meshcat's own export replays its commands through ``fetch("data:...")``,
    which runs them asynchronously; here they are decoded and run in order.
    """
    blobs = [base64.b64decode(b) for b in _FETCH_COMMAND.findall(vis.static_html())]
    return render_html(blobs, title=title)


def export_html(
    robot,
    results,
    path: str | Path,
    *,
    options: SceneOptions | None = None,
    fps: float = 30.0,
) -> Path:
    """Write a self-contained HTML page of ``robot`` replaying ``results``.

    Needs no Meshcat server; the page needs no network.

    Args:
        robot: a :class:`modarm.assembly.robot.Robot`.
        results: what :func:`modarm.viewer.show.as_trajectory` accepts (e.g. a
            :class:`modarm.results.result.SimulationResult`), or ``None`` for the robot at rest.
        path: output file (parent folders are created).
        options: frames and joint axes.
        fps: animation frame rate [1/s].

    Returns:
        The path written.
    """
    vis, recorder = recording_visualizer()
    build_scene(vis, robot, results, options=options, fps=fps)
    path = Path(path)
    page = render_html(recorder.commands, title=getattr(robot, "name", "modarm"))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ViewerError(f"cannot write the HTML export: {err}", source=str(path)) from err

    return write_atomic(path, page.encode("utf-8"))  # OutputWriteError: nothing half-written
