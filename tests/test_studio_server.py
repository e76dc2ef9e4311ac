"""``modarm studio`` as a process: loopback only, token, Host/Origin, allowed paths, 4xx."""

from __future__ import annotations

import http.client
import ipaddress
import json
import socket

import pytest
from studio_fixtures import StudioProcess
from test_viewer_server import listening_sockets, non_loopback_addresses

from modarm.util.paths import ASSEMBLIES_DIR


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    out = tmp_path_factory.mktemp("studio-out")
    proc = StudioProcess([str(ASSEMBLIES_DIR / "paper_b.yaml"), "--out", str(out)])
    proc.out = out
    try:
        yield proc
    finally:
        assert proc.stop() == 0


def request(studio, method, path, body=None, *, token=True, host=None, origin=None, ctype=None):
    conn = http.client.HTTPConnection("127.0.0.1", studio.port, timeout=60)
    headers = {"Host": host or f"127.0.0.1:{studio.port}"}
    if token:
        headers["X-Modarm-Token"] = studio.token if token is True else token
    if origin:
        headers["Origin"] = origin
    data = None
    if body is not None:
        data = json.dumps(body).encode()
        headers["Content-Type"] = ctype or "application/json"
    conn.request(method, path, body=data, headers=headers)
    resp = conn.getresponse()
    text = resp.read().decode()
    conn.close()
    return resp.status, text


def test_listens_on_loopback_only(studio):
    sockets = listening_sockets(studio.process.pid)
    assert [port for _, port in sockets] == [studio.port]
    assert all(ipaddress.ip_address(a).is_loopback for a, _ in sockets), sockets
    for address in non_loopback_addresses():
        with socket.socket() as s:
            s.settimeout(2.0)
            assert s.connect_ex((address, studio.port)) != 0, f"{address}:{studio.port} accepts"


def test_the_token_guards_the_page_and_every_api_call(studio):
    assert request(studio, "GET", f"/?token={studio.token}", token=False)[0] == 200
    assert request(studio, "GET", "/", token=False)[0] == 403
    assert request(studio, "GET", "/?token=wrong", token=False)[0] == 403
    status, text = request(studio, "GET", "/api/state")
    assert status == 200 and json.loads(text)["name"] == "paper_b"
    for method, path, body in (
        ("GET", "/api/state", None),
        ("POST", "/api/undo", {}),
        ("POST", "/api/save", {"path": "x.yaml"}),
    ):
        for token in (False, "not-the-token"):
            status, text = request(studio, method, path, body, token=token)
            assert status == 403, (method, path, token, status)
            assert "token" in json.loads(text)["message"]
    assert not (studio.out / "x.yaml").exists()


def test_foreign_host_and_origin_are_refused(studio):
    for host in ("evil.example:80", f"evil.example:{studio.port}", "127.0.0.1:1"):
        status, text = request(studio, "GET", "/api/state", host=host)
        assert status == 403 and "Host" in json.loads(text)["message"]
    for origin in ("http://evil.example", f"http://evil.example:{studio.port}", "null",
                   f"https://127.0.0.1:{studio.port}"):  # fmt: skip
        status, text = request(studio, "POST", "/api/undo", {}, origin=origin)
        assert status == 403 and "Origin" in json.loads(text)["message"], origin
    status, _ = request(studio, "GET", "/api/state", origin=f"http://localhost:{studio.port}")
    assert status == 200


def test_paths_outside_the_allowed_folders_are_refused(studio):
    for path in ("../escape.yaml", "/tmp/escape.yaml", "/etc/passwd"):
        status, text = request(studio, "POST", "/api/save", {"path": path, "format": "yaml"})
        assert status == 403 and "outside the allowed folders" in json.loads(text)["message"]
    status, _ = request(studio, "POST", "/api/open", {"path": "/etc/passwd"})
    assert status == 403
    status, text = request(studio, "POST", "/api/save", {"path": "ok.yaml", "format": "yaml"})
    assert status == 200 and (studio.out / "ok.yaml").is_file()


def test_bad_requests_get_a_4xx_and_a_message_never_a_traceback(studio):
    cases = [
        (
            "POST",
            "/api/attach",
            {"module": "nope", "connector": "x", "twist_deg": 0, "parent": "l2.distal_side"},
        ),  # fmt: skip
        ("POST", "/api/attach", {"module": "paper_joint"}),
        ("POST", "/api/pose", {"q": "abc"}),
        ("POST", "/api/save", {"path": "a.yaml", "format": "docx"}),
        ("GET", "/api/nothing", None),
        ("POST", "/api/replay", {}),
    ]
    for method, path, body in cases:
        status, text = request(studio, method, path, body)
        assert 400 <= status < 500, (path, body, status, text)
        data = json.loads(text)
        assert data["message"] and "Traceback" not in text, text
    status, text = request(studio, "POST", "/api/undo", {"a": 1}, ctype="text/plain")
    assert status == 415
    attach = json.loads(request(studio, "POST", "/api/attach", cases[0][2])[1])
    assert attach["error"] == "UnknownModuleError"
