"""The viewer in a real headless Chromium: live server and offline HTML export.

Screenshots are saved under ``artifacts/screenshots/`` (ignored by git).
"""

from __future__ import annotations

import numpy as np
import pytest
from browser_util import (
    MESH_COUNT_JS,
    changed,
    hue_mask,
    node_position_js,
    requires_chromium,
    save_png,
    set_visible_js,
    stable_screenshot,
)
from viewer_fixtures import (  # noqa: F401 - fixtures
    chromium,
    live_view_paper_b,
    meshcat_server,
    paper_b,
    synthetic_motion,
)

from modarm.viewer.html import export_html
from modarm.viewer.scene import instance_colors
from modarm.viewer.show import build_scene

pytestmark = [pytest.mark.browser, requires_chromium]

#: Fewest pixels of each instance's hue that count as "that module is drawn".
MIN_COLOR_PIXELS = 25


def test_live_viewer_draws_paper_b_in_instance_colours(live_view_paper_b, chromium, paper_b):  # noqa: F811
    page = chromium.new_page()
    errors = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto(live_view_paper_b.url)
    n_geoms = paper_b.visual_model.ngeoms
    page.wait_for_function(f"({MESH_COUNT_JS})() >= {n_geoms}", timeout=30_000)
    robot = stable_screenshot(page)
    page.evaluate(set_visible_js("/meshcat/modarm", False))
    empty = stable_screenshot(page)
    save_png(robot, "live_paper_b")
    save_png(empty, "live_paper_b_empty")

    drawn = changed(robot, empty)
    fraction = drawn.mean()
    assert 0.005 < fraction < 0.5, f"robot covers {fraction:.2%} of the view"
    for name, rgba in instance_colors(paper_b).items():
        count = int((hue_mask(robot, rgba) & drawn).sum())
        assert count >= MIN_COLOR_PIXELS, f"instance '{name}' colour {rgba}: {count} pixels"
    assert errors == []


def test_exported_html_plays_offline(chromium, paper_b, tmp_path):  # noqa: F811
    motion = synthetic_motion()
    html = export_html(paper_b, motion, tmp_path / "paper_b.html")
    page = chromium.new_page()
    requests, errors = [], []
    chromium.route(
        "**/*",
        lambda route: route.continue_() if route.request.url.startswith("file:") else route.abort(),
    )
    page.on("request", lambda request: requests.append(request.url))
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto(html.as_uri())
    page.wait_for_function("window.modarm_scene_ready === true", timeout=30_000)
    assert requests == [html.as_uri()], "the page must not request anything but itself"
    assert errors == []

    duration = page.evaluate("viewer.animator.duration")
    assert duration == pytest.approx(motion.duration, abs=1e-6)
    node = "/meshcat/modarm/robot/visuals/l2_body_0"
    shots = {}
    page.evaluate("viewer.animator.pause()")
    for tau in (0.0, 1.0):
        page.evaluate(f"viewer.animator.time_scrubber.setValue({tau})")
        shots[tau] = stable_screenshot(page)
        save_png(shots[tau], f"html_paper_b_t{tau:g}")
        # The animated node sits where forward kinematics puts it at q(tau).
        expected = _geometry_translation(paper_b, motion, tau, "l2_body_0")
        assert np.allclose(page.evaluate(node_position_js(node)), expected, atol=1e-5)
    page.evaluate(set_visible_js("/meshcat/modarm", False))
    empty = stable_screenshot(page)

    moved = changed(shots[0.0], shots[1.0])
    robot_either = changed(shots[0.0], empty) | changed(shots[1.0], empty)
    assert moved.mean() > 0.002, f"only {moved.mean():.3%} of the pixels changed"
    outside = (moved & ~robot_either).sum() / moved.sum()
    assert outside < 0.02, f"{outside:.1%} of the changed pixels are not the robot's"
    assert requests == [html.as_uri()]
    assert errors == []


def _geometry_translation(robot, motion, tau, geometry):
    import pinocchio as pin

    q = np.array([np.interp(motion.t[0] + tau, motion.t, motion.q[:, j]) for j in range(2)])
    data, gdata = robot.model.createData(), robot.visual_model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, robot.visual_model, gdata)
    return gdata.oMg[robot.visual_model.getGeometryId(geometry)].translation


def test_browser_on_a_reused_server_sees_no_stale_replay(meshcat_server, chromium, paper_b):  # noqa: F811
    vis = meshcat_server.visualizer()
    build_scene(vis, paper_b, synthetic_motion())  # a replay: robot, ghost, animation
    build_scene(meshcat_server.visualizer(), paper_b, None)  # then the robot at rest
    page = chromium.new_page()
    page.goto(meshcat_server.address.web_url)
    n_geoms = paper_b.visual_model.ngeoms
    page.wait_for_function(f"({MESH_COUNT_JS})() >= {n_geoms}", timeout=30_000)
    stable_screenshot(page)
    assert page.evaluate(MESH_COUNT_JS) == n_geoms  # no ghost
    assert page.evaluate("viewer.animator.actions.length") == 0
    assert page.evaluate("viewer.animator.duration") == 0
