"""The Meshcat server: loopback-only sockets, process lifetime, clean state on reuse."""

from __future__ import annotations

import base64
import contextlib
import ipaddress
import re
import socket
import subprocess
import sys

import meshcat.geometry
import psutil
import pytest
import umsgpack
from viewer_fixtures import meshcat_server, paper_b, synthetic_motion, ur5  # noqa: F401

from modarm.errors import ViewerError
from modarm.viewer.server import MeshcatServer, connect
from modarm.viewer.show import build_scene

_BLOB = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)')


def gone(pid: int) -> bool:
    """The process has exited (a zombie awaiting its reaper counts as exited)."""
    try:
        return psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True


def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket process ``pid`` listens on."""
    return [
        (c.laddr.ip, c.laddr.port)
        for c in psutil.Process(pid).net_connections(kind="tcp")
        if c.status == psutil.CONN_LISTEN
    ]


def non_loopback_addresses() -> list[str]:
    """This machine's IPv4 addresses other than 127.0.0.0/8."""
    out = []
    for addrs in psutil.net_if_addrs().values():
        for a in addrs:
            if a.family == socket.AF_INET and not ipaddress.ip_address(a.address).is_loopback:
                out.append(a.address)
    return out


def scene_commands(vis) -> list[dict]:
    """The commands a new browser would receive from the server, decoded."""
    return [umsgpack.unpackb(base64.b64decode(b)) for b in _BLOB.findall(vis.static_html())]


def test_server_listens_on_loopback_only(meshcat_server):  # noqa: F811
    sockets = listening_sockets(meshcat_server.pid)
    ports = {port for _, port in sockets}
    zmq_port = int(meshcat_server.address.zmq_url.rsplit(":", 1)[1])
    web_port = int(meshcat_server.address.web_url.split(":")[2].split("/")[0])
    assert ports == {zmq_port, web_port}
    for address, port in sockets:
        assert ipaddress.ip_address(address).is_loopback, f"port {port} listens on {address}"
    assert meshcat_server.address.web_url.startswith("http://127.0.0.1:")
    # Nothing answers on the machine's other addresses.
    for address in non_loopback_addresses():
        with socket.socket() as s:
            s.settimeout(2.0)
            assert s.connect_ex((address, web_port)) != 0, f"{address}:{web_port} accepts"


def test_close_kills_the_server_process():
    server = MeshcatServer.start()
    pid = server.pid
    assert psutil.pid_exists(pid) and server.running
    server.close()
    server.close()  # idempotent
    assert not server.running
    assert gone(pid)


def test_connect_to_silent_url_raises_viewer_error():
    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ViewerError, match=f"tcp://127.0.0.1:{port}"):
        connect(f"tcp://127.0.0.1:{port}", timeout=0.3)
    with pytest.raises(ViewerError, match="tcp://"):
        connect("http://127.0.0.1:7000/static/")


def test_reused_server_drops_stale_animation_and_geometry(meshcat_server, paper_b, ur5):  # noqa: F811
    vis = meshcat_server.visualizer()
    build_scene(vis, paper_b, synthetic_motion())
    vis["/meshcat/other_tool/box"].set_object(meshcat.geometry.Box([0.1, 0.1, 0.1]))
    first = scene_commands(vis)
    animations = [c for c in first if c["type"] == "set_animation"]
    assert len(animations) == 1 and len(animations[0]["animations"]) > 0
    assert any(c["path"].startswith("/meshcat/modarm/ghost/") for c in first)
    assert any(c["path"] == "/meshcat/other_tool/box" for c in first)

    vis = meshcat_server.visualizer()  # a new client on the same server
    build_scene(vis, ur5, None)
    second = scene_commands(vis)
    animations = [c for c in second if c["type"] == "set_animation"]
    assert all(len(c["animations"]) == 0 for c in animations), "a stale animation survived"
    drawn = {c["path"] for c in second if c["type"] == "set_object"}
    expected = {f"/meshcat/modarm/robot/visuals/{g.name}" for g in ur5.visual_model.geometryObjects}
    assert {p for p in drawn if p.startswith("/meshcat/")} == expected


_STARTER = """
import sys, time
from modarm.viewer.server import MeshcatServer
server = MeshcatServer.start()
print(server.pid, flush=True)
time.sleep(600)
"""


def test_server_does_not_outlive_a_killed_parent():
    parent = subprocess.Popen([sys.executable, "-c", _STARTER], stdout=subprocess.PIPE, text=True)
    try:
        server_pid = int(parent.stdout.readline())
        assert psutil.Process(server_pid).ppid() == parent.pid
    finally:
        parent.kill()  # SIGKILL: no atexit, no finally in the parent
        parent.wait()
        parent.stdout.close()
    with contextlib.suppress(psutil.NoSuchProcess):  # SIGTERMed by the kernel, then reaped
        psutil.Process(server_pid).wait(timeout=20)
    assert gone(server_pid)
