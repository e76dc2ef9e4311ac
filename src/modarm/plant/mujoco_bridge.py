"""MuJoCo as a second physics engine, to cross-check the Pinocchio plant.

MuJoCo reads the URDF with visual and collision elements removed (no meshes are
needed for dynamics) and a ``<mujoco><compiler .../></mujoco>`` block:
``discardvisual``, ``balanceinertia="false"`` (keep inertias as given) and
``inertiafromgeom="false"`` (massless links stay massless instead of getting
inertia from geometry). Rotor inertia, which URDF cannot express, is copied
from the plant's ``armature`` to ``dof_armature``. Joints are matched by name;
MuJoCo joints the plant does not have (joints locked in the Pinocchio model,
e.g. the fingers of the example-robot-data Panda) are held at q = 0, qd = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.errors import ModarmError, VerificationError
from modarm.plant.plant import Plant


def _import_mujoco():
    try:
        import mujoco
    except ImportError as err:  # pragma: no cover - exercised only without mujoco
        raise ModarmError(
            "the MuJoCo comparison needs the 'mujoco' package: pip install mujoco"
        ) from err
    return mujoco


def mujoco_urdf(urdf: str) -> str:
    """URDF text prepared for MuJoCo (see the module docstring)."""
    from lxml import etree

    from modarm.util.xml_safe import parse_xml

    root = parse_xml(urdf.encode(), source="<urdf>")
    for tag in ("visual", "collision"):
        for el in list(root.iter(tag)):
            el.getparent().remove(el)
    for el in list(root.findall("mujoco")):
        root.remove(el)
    mj = etree.SubElement(root, "mujoco")
    etree.SubElement(
        mj, "compiler", discardvisual="true", balanceinertia="false", inertiafromgeom="false"
    )
    return etree.tostring(root, encoding="unicode")


@dataclass(frozen=True)
class MujocoPlant:
    """A MuJoCo model of a plant, with the plant's joints located in it.

    Attributes:
        model: the ``mujoco.MjModel``.
        qadr: qpos address of each plant joint, in plant order, (n,).
        vadr: dof address of each plant joint, in plant order, (n,).
    """

    model: object
    qadr: np.ndarray
    vadr: np.ndarray

    def dynamics(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's M(q) (n, n) [kg.m^2] and bias C qd + G (n,) [N.m] on the plant's joints."""
        mujoco = _import_mujoco()
        data = mujoco.MjData(self.model)
        data.qpos[self.qadr] = q
        data.qvel[self.vadr] = qd
        mujoco.mj_forward(self.model, data)
        dense = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, data, dense)
        return dense[np.ix_(self.vadr, self.vadr)], data.qfrc_bias[self.vadr].copy()


def load_mujoco(plant: Plant, urdf: str) -> MujocoPlant:
    """Load ``urdf`` in MuJoCo with the plant's gravity and armature.

    Raises:
        ModarmError: mujoco is not installed.
        VerificationError: MuJoCo rejects the URDF or lacks one of the plant's joints.
    """
    mujoco = _import_mujoco()
    try:
        model = mujoco.MjModel.from_xml_string(mujoco_urdf(urdf))
    except ValueError as err:
        raise VerificationError(f"MuJoCo cannot load the URDF of '{plant.name}': {err}") from err
    valid = [model.joint(k).name for k in range(model.njnt)]
    qadr, vadr = [], []
    for jname in plant.joint_names:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, jname)
        if jid < 0:
            raise VerificationError(
                f"MuJoCo model has no joint '{jname}'; its joints: {', '.join(valid)}"
            )
        qadr.append(int(model.jnt_qposadr[jid]))
        vadr.append(int(model.jnt_dofadr[jid]))
    model.opt.gravity[:] = plant.gravity
    model.dof_armature[vadr] = np.asarray(plant.model.armature, dtype=float)
    return MujocoPlant(model=model, qadr=np.array(qadr), vadr=np.array(vadr))


def compare_with_mujoco(
    plant: Plant, urdf: str, q: np.ndarray, qd: np.ndarray
) -> tuple[float, float]:
    """max |M - M_mujoco| and max |C qd + G - qfrc_bias| over the states q, qd (B, n)."""
    mj = load_mujoco(plant, urdf)
    m_err = bias_err = 0.0
    for qk, qdk in zip(q, qd, strict=True):
        m_mj, bias = mj.dynamics(qk, qdk)
        m_err = max(m_err, float(np.abs(plant.mass_matrix(qk) - m_mj).max()))
        bias_err = max(bias_err, float(np.abs(plant.nonlinear_effects(qk, qdk) - bias).max()))
    return m_err, bias_err
