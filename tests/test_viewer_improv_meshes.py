"""An IMPROV assembly drawn with its STL meshes, in a real headless Chromium.

The offline page of ``assemblies/improv_6dof.yaml`` is opened in Debian's
chromium; each STL link (IMPROV L8, L9, L3) must arrive in three.js with exactly
the triangles of its binary STL file (3 vertices each), and hiding the STL
nodes must clear a visible part of the picture. Screenshots are saved under
``artifacts/screenshots/``.
"""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from browser_util import (
    MESH_COUNT_JS,
    changed,
    requires_chromium,
    save_png,
    set_visible_js,
    stable_screenshot,
)
from viewer_fixtures import chromium  # noqa: F401 - fixture

from modarm.assembly.robot import load_robot
from modarm.util.paths import ASSEMBLIES_DIR
from modarm.viewer.html import export_html

pytestmark = [pytest.mark.browser, requires_chromium]

VISUALS = "/meshcat/modarm/robot/visuals"


def stl_triangles(path: str) -> int:
    """Triangle count of a binary STL (80-byte header, uint32 count, 50 bytes per facet)."""
    raw = Path(path).read_bytes()
    (count,) = struct.unpack("<I", raw[80:84])
    assert len(raw) == 84 + 50 * count, "not a binary STL"
    return count


def vertex_count_js(path: str) -> str:
    parts = [p for p in path.split("/") if p]
    return (
        f"(() => {{ let n = 0; viewer.scene_tree.find({parts!r}).object.traverse("
        "o => { if (o.isMesh) n += o.geometry.attributes.position.count; }); return n; })()"
    )


def test_improv_stl_meshes_are_drawn(chromium, tmp_path):  # noqa: F811
    robot = load_robot(ASSEMBLIES_DIR / "improv_6dof.yaml")
    stl = {
        g.name: g.meshPath
        for g in robot.visual_model.geometryObjects
        if g.meshPath.endswith(".stl")
    }
    assert len(stl) == 3  # L8, L9, L3
    html = export_html(robot, None, tmp_path / "improv_6dof.html")
    page = chromium.new_page()
    errors = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto(html.as_uri())
    page.wait_for_function("window.modarm_scene_ready === true", timeout=60_000)
    page.wait_for_function(f"({MESH_COUNT_JS})() >= {robot.visual_model.ngeoms}", timeout=60_000)
    for name, mesh in stl.items():
        assert page.evaluate(vertex_count_js(f"{VISUALS}/{name}")) == 3 * stl_triangles(mesh), name
    drawn = stable_screenshot(page)
    for name in stl:
        page.evaluate(set_visible_js(f"{VISUALS}/{name}", False))
    without = stable_screenshot(page)
    save_png(drawn, "improv_6dof_meshes")
    save_png(without, "improv_6dof_without_stl")
    fraction = changed(drawn, without).mean()
    assert fraction > 0.003, f"the STL links cover only {fraction:.2%} of the view"
    assert errors == []
