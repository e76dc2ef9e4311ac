"""MuJoCo as a second physics engine, to cross-check the Pinocchio plant.

MuJoCo reads the exported URDF with a ``<mujoco><compiler .../></mujoco>`` block:
``discardvisual`` (visual meshes are irrelevant), ``balanceinertia="false"``
(keep inertias as given) and ``inertiafromgeom="false"`` (massless links stay
massless instead of getting inertia from their collision geometry). Rotor
inertia, which URDF cannot express, is copied to ``dof_armature``.
"""

from __future__ import annotations

import numpy as np

from modarm.errors import ModarmError
from modarm.robot import Robot, read_rotor_inertia

COMPILER_BLOCK = (
    '<mujoco><compiler discardvisual="true" balanceinertia="false" '
    'inertiafromgeom="false"/></mujoco>'
)


def _import_mujoco():
    try:
        import mujoco
    except ImportError as err:  # pragma: no cover - exercised only without mujoco
        raise ModarmError("the MuJoCo cross-check needs 'pip install mujoco'") from err
    return mujoco


def mujoco_model(robot: Robot):
    """A ``mujoco.MjModel`` of ``robot`` from its URDF, gravity and armature set."""
    mujoco = _import_mujoco()
    text = robot.urdf
    start = text.index("<robot")
    end = text.index(">", start) + 1
    text = text[:end] + COMPILER_BLOCK + text[end:]
    try:
        model = mujoco.MjModel.from_xml_string(text)
    except ValueError as err:
        raise ModarmError(f"MuJoCo cannot load the URDF of '{robot.name}': {err}") from err
    if model.nv != robot.model.nv:
        raise ModarmError(f"MuJoCo has {model.nv} DOF, Pinocchio {robot.model.nv}")
    model.opt.gravity[:] = robot.plant.gravity
    for jname, val in read_rotor_inertia(robot.urdf).items():
        model.dof_armature[model.joint(jname).dofadr[0]] = val
    return model


def mujoco_dynamics(model, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's M(q) (n, n) [kg.m^2] and bias forces C qd + G (n,) [N.m].

    Assumes the MuJoCo joint order equals Pinocchio's (true for serial chains from URDF).
    """
    mujoco = _import_mujoco()
    data = mujoco.MjData(model)
    data.qpos[:] = q
    data.qvel[:] = qd
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    return mass, data.qfrc_bias.copy()
