"""``modarm view``: HTML export, an existing server, the live server process, bad input."""

from __future__ import annotations

import ipaddress

import numpy as np
import psutil
import pytest
from viewer_fixtures import (  # noqa: F401 - fixtures
    embedded_commands,
    live_view_paper_b,
    meshcat_server,
    synthetic_motion,
)

from modarm.cli import main
from modarm.results.result import SimulationResult
from modarm.util.paths import ASSEMBLIES_DIR

PAPER_B = str(ASSEMBLIES_DIR / "paper_b.yaml")


def write_results(path):
    """A results file as the simulator writes it, with the synthetic motion."""
    motion = synthetic_motion()
    count, n = motion.q.shape
    zeros = np.zeros((count, n))
    result = SimulationResult(
        t=motion.t,
        q=motion.q,
        qd=zeros,
        tau=zeros,
        t_z=motion.t,
        z=np.zeros((count, 1)),
        y=motion.q_ref,
        yd=zeros,
        ydd=zeros,
    )
    return result.save(path)[0]


def test_html_export_with_results(tmp_path, capsys):
    npz = write_results(tmp_path / "run")
    out = tmp_path / "paper_b.html"
    code = main(["view", PAPER_B, "--results", str(npz), "--html", str(out), "--no-open"])
    assert code == 0
    commands = embedded_commands(out.read_text(encoding="utf-8"))
    animation = [c for c in commands if c["type"] == "set_animation"][-1]
    clip = animation["animations"][0]["clip"]
    last_frame = clip["tracks"][0]["keys"][-1]["time"]
    assert last_frame / clip["fps"] == pytest.approx(2.0, abs=1e-12)  # the duration [s]
    assert f"viewer: {out.resolve().as_uri()}" in capsys.readouterr().out


def test_existing_server_gets_the_scene_and_the_url_is_printed(meshcat_server, capsys):  # noqa: F811
    code = main(
        [
            "view",
            PAPER_B,
            "--zmq-url",
            meshcat_server.address.zmq_url,
            "--no-open",
            "--frames",
            "--joint-axes",
        ]
    )
    assert code == 0
    assert f"viewer: {meshcat_server.address.web_url}" in capsys.readouterr().out
    scene = meshcat_server.visualizer().static_html()
    assert "base64," in scene and meshcat_server.running


def test_bad_input_exits_2_and_names_the_problem(tmp_path, capsys):
    (tmp_path / "robot.txt").write_text("x")
    assert main(["view", str(tmp_path / "robot.txt"), "--html", str(tmp_path / "o.html")]) == 2
    err = capsys.readouterr().err
    assert "robot.txt" in err and ".yaml" in err and ".urdf" in err
    assert main(["view", PAPER_B, "--results", str(tmp_path / "none.npz"), "--html", "x"]) == 2
    assert "none.npz" in capsys.readouterr().err
    assert main(["view", PAPER_B, "--zmq-url", "localhost:6000"]) == 2
    assert "tcp://" in capsys.readouterr().err


def test_live_view_serves_on_loopback_and_leaves_no_process(live_view_paper_b):  # noqa: F811
    view = live_view_paper_b
    assert view.url.startswith("http://127.0.0.1:")
    children = psutil.Process(view.process.pid).children(recursive=True)
    assert children, "modarm view must run its Meshcat server as a child process"
    listening = [
        c.laddr
        for p in [psutil.Process(view.process.pid), *children]
        for c in p.net_connections(kind="tcp")
        if c.status == psutil.CONN_LISTEN
    ]
    assert len(listening) == 2  # ZeroMQ commands and HTTP/WebSocket
    assert all(ipaddress.ip_address(a.ip).is_loopback for a in listening), listening
    pids = [p.pid for p in children]
    assert view.stop() == 0
    assert not any(psutil.pid_exists(pid) for pid in pids)
