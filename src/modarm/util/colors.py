"""The colours of module instances: one palette for the composed URDF and every viewer."""

from __future__ import annotations

RGBA = tuple[float, float, float, float]
"""A colour (r, g, b, a), each in [0, 1]."""

#: Distinct instance colours (r, g, b, a), cycled in instance order (Tableau 10).
PALETTE: tuple[RGBA, ...] = (
    (0.122, 0.467, 0.706, 1.0),
    (1.000, 0.498, 0.055, 1.0),
    (0.173, 0.627, 0.173, 1.0),
    (0.839, 0.153, 0.157, 1.0),
    (0.580, 0.404, 0.741, 1.0),
    (0.549, 0.337, 0.294, 1.0),
    (0.890, 0.467, 0.761, 1.0),
    (0.498, 0.498, 0.498, 1.0),
    (0.737, 0.741, 0.133, 1.0),
    (0.090, 0.745, 0.812, 1.0),
)
