"""The paper's closed-form dynamics of section IV, written out as reference code.

Configuration a (parallel axes) and b (perpendicular axes), eq. (1):
M(q) qdd + C(q, qd) qd + G(q) = u, with the coefficients exactly as printed
(4-digit rounding: 0.1166 and 0.0583 stand for 7/60 and 7/120).
"""

from __future__ import annotations

import numpy as np


def mass_a(q):
    c2 = np.cos(q[1])
    return np.array([[0.36 * c2 + 0.6066, 0.18 * c2 + 0.1233], [0.18 * c2 + 0.1233, 0.1233]])


def coriolis_a(q, qd):
    s2 = np.sin(q[1])
    return np.array(
        [
            [-0.36 * s2 * qd[1], -0.18 * s2 * qd[1]],
            [0.18 * s2 * (qd[0] - qd[1]), 0.18 * s2 * qd[0]],
        ]
    )


def gravity_a(q):
    return np.array(
        [
            -5.88 * np.sin(q[0] + q[1]) - 17.64 * np.sin(q[0]),
            -5.88 * np.sin(q[0] + q[1]),
        ]
    )


def mass_b(q):
    c2 = np.cos(q[1])
    return np.array([[0.17 - 0.1166 * c2**2, -0.06 * c2], [-0.06 * c2, 0.1233]])


def coriolis_b(q, qd):
    s2, s22 = np.sin(q[1]), np.sin(2 * q[1])
    return np.array(
        [
            [0.1166 * s22 * qd[1], 0.06 * s2 * qd[1]],
            [0.06 * s2 * qd[1] - 0.0583 * s22 * qd[0], -0.06 * s2 * qd[0]],
        ]
    )


def gravity_b(q):
    return np.array(
        [
            -5.88 * np.cos(q[0]) * np.sin(q[1]) + 3.92 * np.sin(q[0]),
            -5.88 * np.sin(q[0]) * np.cos(q[1]),
        ]
    )


PAPER = {
    "paper_a": (mass_a, coriolis_a, gravity_a),
    "paper_b": (mass_b, coriolis_b, gravity_b),
}
