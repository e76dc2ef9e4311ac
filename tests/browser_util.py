"""Helpers for the viewer's real-browser tests (Debian chromium driven by Playwright).

No fixtures here (see ``viewer_fixtures.py``): launching, screenshots that wait
for the rendering to settle, and pixel masks.
"""

from __future__ import annotations

import colorsys
import io
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 640, "height": 480}
REPO = Path(__file__).resolve().parents[1]
SCREENSHOT_DIR = REPO / "artifacts" / "screenshots"

requires_chromium = pytest.mark.skipif(
    not CHROMIUM.exists(),
    reason="Debian chromium is not installed at /usr/bin/chromium (.ci/run installs it)",
)

#: JS: number of three.js meshes in the scene (the grid and axes are lines, not meshes).
MESH_COUNT_JS = "() => { let n = 0; viewer.scene.traverse(o => { if (o.isMesh) n++; }); return n; }"


def set_visible_js(path: str, visible: bool) -> str:
    """JS statement that shows or hides a Meshcat node through the viewer's command API."""
    value = "true" if visible else "false"
    return (
        f"viewer.handle_command({{type: 'set_property', path: '{path}', "
        f"property: 'visible', value: {value}}})"
    )


def node_position_js(path: str) -> str:
    """JS expression: the local position of the Meshcat node at ``path`` (a '/' path)."""
    parts = [p for p in path.split("/") if p]
    return f"viewer.scene_tree.find({parts!r}).object.position.toArray()"


def png_to_array(data: bytes) -> np.ndarray:
    """(H, W, 3) uint8 RGB array of a PNG."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def stable_screenshot(page, max_shots: int = 30) -> np.ndarray:
    """Screenshot once two consecutive frames are identical (the scene has settled).

    Each attempt waits for two animation frames first; fails the test if the
    image keeps changing for ``max_shots`` attempts.
    """
    previous = None
    for _ in range(max_shots):
        page.evaluate(
            "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"
        )
        shot = png_to_array(page.screenshot())
        if previous is not None and np.array_equal(shot, previous):
            return shot
        previous = shot
    pytest.fail(f"the page did not settle within {max_shots} screenshots")


def save_png(image: np.ndarray, name: str) -> Path:
    """Save ``image`` as ``artifacts/screenshots/<name>.png``; returns the path."""
    from PIL import Image

    SCREENSHOT_DIR.mkdir(parents=True, exist_ok=True)
    path = SCREENSHOT_DIR / f"{name}.png"
    Image.fromarray(image).save(path)
    return path


def changed(a: np.ndarray, b: np.ndarray, tol: int = 24) -> np.ndarray:
    """(H, W) mask of pixels whose largest channel difference exceeds ``tol`` (of 255)."""
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2) > tol


def hue_mask(image: np.ndarray, rgb, hue_tol_deg: float = 10.0, min_sat: float = 0.35):
    """(H, W) mask of saturated pixels whose hue is within ``hue_tol_deg`` of ``rgb``'s.

    Lambert shading by white light scales a colour, which keeps its hue; specular
    highlights desaturate it and are left out by ``min_sat``.
    """
    target = colorsys.rgb_to_hsv(*map(float, rgb[:3]))[0]
    x = image.astype(float) / 255.0
    mx, mn = x.max(axis=2), x.min(axis=2)
    delta = mx - mn
    sat = np.where(mx > 0, delta / np.maximum(mx, 1e-12), 0.0)
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    d = np.maximum(delta, 1e-12)
    hue = (
        np.select(
            [mx == r, mx == g],
            [((g - b) / d) % 6.0, (b - r) / d + 2.0],
            (r - g) / d + 4.0,
        )
        / 6.0
    )
    dh = np.abs(hue - target)
    dh = np.minimum(dh, 1.0 - dh)
    return (sat >= min_sat) & (mx > 0.15) & (dh <= hue_tol_deg / 360.0)
