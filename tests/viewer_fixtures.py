"""Fixtures of the viewer tests: real robots, a synthetic motion, a Meshcat server,
headless Chromium, and ``modarm view`` running as a process.

Import the fixtures you use into the test module (``from viewer_fixtures import ...``).
Every fixture tears down what it started (server processes, browsers).
"""

from __future__ import annotations

import base64
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import umsgpack
from browser_util import CHROMIUM, CHROMIUM_ARGS, REPO, VIEWPORT

from modarm.assembly.example_robots import load_example_robot
from modarm.assembly.robot import load_robot
from modarm.util.paths import ASSEMBLIES_DIR
from modarm.viewer.replay import Trajectory
from modarm.viewer.server import MeshcatServer


@pytest.fixture(scope="session")
def paper_b():
    """The paper's configuration b, built by the assembler."""
    return load_robot(ASSEMBLIES_DIR / "paper_b.yaml")


@pytest.fixture(scope="session")
def ur5():
    """UR5 from example-robot-data (Collada visual meshes)."""
    return load_example_robot("ur5")


_COMMANDS = re.compile(r"var commands = (\[.*?\]);", re.S)


def embedded_commands(html: str) -> list[dict]:
    """The Meshcat commands an exported page replays, decoded."""
    blobs = json.loads(_COMMANDS.search(html).group(1))
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def synthetic_motion(duration: float = 2.0, samples: int = 201) -> Trajectory:
    """A smooth 2-joint motion and a reference leading it by 0.2 s.

    q1(t) = 0.9 sin(pi t / duration), q2(t) = 1.2 (1 - cos(pi t / duration)) [rad].
    """
    t = np.linspace(0.0, duration, samples)

    def q_of(s):
        w = np.pi * s / duration
        return np.stack([0.9 * np.sin(w), 1.2 * (1.0 - np.cos(w))], axis=1)

    return Trajectory(t, q_of(t), q_of(t + 0.2))


@pytest.fixture
def meshcat_server():
    """A loopback Meshcat server process, killed after the test."""
    server = MeshcatServer.start()
    try:
        yield server
    finally:
        server.close()


@pytest.fixture
def chromium(tmp_path):
    """A headless Debian Chromium context with a fresh profile (Playwright)."""
    if not CHROMIUM.exists():
        pytest.skip("Debian chromium is not installed at /usr/bin/chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(tmp_path / "chromium-profile"),
            executable_path=str(CHROMIUM),
            args=CHROMIUM_ARGS,
            headless=True,
            viewport=VIEWPORT,
        )
        try:
            yield context
        finally:
            context.close()


class ViewProcess:
    """``modarm view`` running in its own process group, with the URLs it printed."""

    URL = re.compile(r"^viewer: (\S+)$")
    ZMQ = re.compile(r"^zmq_url: (\S+)$")

    def __init__(self, args: list[str], timeout: float = 60.0) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "modarm.cli", "view", *args],
            cwd=REPO,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        self.lines: list[str] = []
        self.url = self.zmq_url = None
        done = threading.Event()

        def read() -> None:
            for line in self.process.stdout:
                self.lines.append(line.rstrip("\n"))
                if m := self.URL.match(self.lines[-1]):
                    self.url = m.group(1)
                if m := self.ZMQ.match(self.lines[-1]):
                    self.zmq_url = m.group(1)
                if self.url and self.zmq_url:
                    done.set()
            done.set()

        threading.Thread(target=read, daemon=True).start()
        if not done.wait(timeout) or self.url is None or self.zmq_url is None:
            self.stop()
            pytest.fail(f"modarm view printed no URLs: {self.lines} {self.process.stderr.read()}")

    def stop(self, timeout: float = 15.0) -> int:
        """SIGTERM (then SIGKILL) the whole process group; returns the exit code."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:  # the server child must be gone too
            try:
                os.killpg(self.process.pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.05)
        else:
            os.killpg(self.process.pid, signal.SIGKILL)
        return self.process.returncode


@pytest.fixture
def live_view_paper_b():
    """``modarm view assemblies/paper_b.yaml --no-open`` running; stopped after the test."""
    view = ViewProcess([str(ASSEMBLIES_DIR / "paper_b.yaml"), "--no-open"])
    try:
        yield view
    finally:
        view.stop()
