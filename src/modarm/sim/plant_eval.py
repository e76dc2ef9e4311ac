"""The plant as the simulation core sees it: forward and inverse dynamics of eq. (1).

Two plant objects, one interface (``plant.n``, ``plant.damping``, ``plant.coulomb``):

* :class:`CompiledPlant` - the model flattened for :mod:`modarm.plant.aba` (numba typed);
* :class:`PinocchioPlant` - the Pinocchio model itself
  (a :class:`modarm.control.model.ModelTable`, the form a controller's own model has too),
  for the plain-Python path and for models the compiled kernels do not cover.

Both carry the external-wrench table ``ext`` (n, :data:`modarm.plant.aba.E_SIZE`): the
wrenches acting on the bodies now (a wrench pulse writes it at its edges,
:mod:`modarm.sim.events`). The compiled ABA applies it in its pass 1; the plain path turns
it into ``fext`` (one ``pinocchio.Force`` per joint, in the joint's frame) for
``pinocchio.aba(model, data, q, v, tau, fext)``.

:func:`forward_dynamics` and :func:`inverse_dynamics` (:mod:`modarm.control.model`) are
plain Python functions calling ``pinocchio.aba`` / ``pinocchio.rnea``; inside compiled
code (``@njit``) numba uses their overloads below, the compiled ABA / RNEA, which equal
Pinocchio to rounding. :func:`compiled_tables` gives a controller's tables their
compiled form (every model in them compiled).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import types
from numba.extending import overload

from modarm.control.model import ModelTable, inverse_dynamics
from modarm.plant import aba as A


class CompiledPlant(NamedTuple):
    """The plant for compiled code (arrays of :class:`modarm.plant.aba.CompiledModel`).

    Attributes:
        n: joints. parent, kind, fm, gravity: the flattened model.
        damping, coulomb: joint friction b_i [N.m.s/rad], c_i [N.m], (n,).
        wk, acc: work of the compiled kernels (one plant per thread).
        ext: external wrenches on the bodies, (n, E_SIZE) (:mod:`modarm.plant.aba`).
    """

    n: int
    parent: np.ndarray
    kind: np.ndarray
    fm: np.ndarray
    gravity: np.ndarray
    damping: np.ndarray
    coulomb: np.ndarray
    wk: np.ndarray
    acc: np.ndarray
    ext: np.ndarray


class PinocchioPlant(ModelTable):
    """The plant for the plain-Python path: a Pinocchio model, its data, joint friction
    and the external-wrench table ``ext`` (n, E_SIZE), as :class:`CompiledPlant`'s."""

    def __init__(self, model: pin.Model, damping: object, coulomb: object) -> None:
        super().__init__(model, damping, coulomb)
        self.ext = A.no_wrench(self.n)


def compiled_plant(model: pin.Model, damping: object, coulomb: object) -> CompiledPlant:
    """:class:`CompiledPlant` of ``model``.

    Raises:
        modarm.plant.aba.UnsupportedJointError: a joint the compiled kernels do not cover.
    """
    cm = A.compile_model(model)
    return CompiledPlant(
        cm.n,
        cm.parent,
        cm.kind,
        cm.fm,
        cm.gravity,
        np.ascontiguousarray(damping, dtype=float).reshape(-1),
        np.ascontiguousarray(coulomb, dtype=float).reshape(-1),
        cm.work(),
        np.zeros(12),
        A.no_wrench(cm.n),
    )


def external_forces(plant: PinocchioPlant, q: np.ndarray) -> list | None:
    """``fext`` for ``pinocchio.aba`` from ``plant.ext`` at q (None: no wrench acts): per
    joint i, f = ^0R_i^T F + f_loc, n = ^0R_i^T T + r x ^0R_i^T F + n_loc (joint i's frame;
    ^0R_i from ``pinocchio.forwardKinematics``)."""
    ext = plant.ext
    rows = np.flatnonzero(ext[:, A.E_ON])
    if rows.size == 0:
        return None
    model, data = plant.model, plant.data
    pin.forwardKinematics(model, data, q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for r in rows:
        e = ext[r]
        rot = data.oMi[int(r) + 1].rotation
        f = rot.T @ e[A.E_F : A.E_F + 3]
        n = rot.T @ e[A.E_T : A.E_T + 3] + np.cross(e[A.E_R : A.E_R + 3], f)
        fext[int(r) + 1] = pin.Force(f + e[A.E_LOC : A.E_LOC + 3], n + e[A.E_LOC + 3 : A.E_LOC + 6])
    return fext


def forward_dynamics(plant, y, tau, out):
    """qdd = ABA(q, qd, tau, f_ext) into out[n:2n]; q = y[:n], qd = y[n:2n], tau (n,)
    [N.m], f_ext from ``plant.ext`` (:func:`external_forces`)."""
    n = plant.n
    q, v, t = np.array(y[:n]), np.array(y[n : 2 * n]), np.array(tau[:n])
    fext = external_forces(plant, q)
    if fext is None:
        qdd = pin.aba(plant.model, plant.data, q, v, t)
    else:
        qdd = pin.aba(plant.model, plant.data, q, v, t, fext)
    for i in range(n):
        out[n + i] = float(qdd[i])


def compiled_tables(tables: object) -> object:
    """``tables`` (a controller's NamedTuple) with every :class:`ModelTable` in it, at any
    depth, replaced by its :class:`CompiledPlant`.

    Raises:
        modarm.plant.aba.UnsupportedJointError: a model the compiled kernels do not cover.
    """
    if isinstance(tables, ModelTable):
        return compiled_plant(tables.model, tables.damping, tables.coulomb)
    if isinstance(tables, tuple) and hasattr(tables, "_fields"):
        return type(tables)(*(compiled_tables(v) for v in tables))
    return tables


def _is_compiled(plant) -> bool:
    return isinstance(plant, types.BaseNamedTuple) and plant.instance_class is CompiledPlant


def _overload_compiled(py_func, kernel) -> None:
    """Register ``kernel`` (:mod:`modarm.plant.aba`) as the compiled version of ``py_func``."""

    @overload(py_func, jit_options={"error_model": "numpy"})
    def _compiled(plant, y, v, out):
        if not _is_compiled(plant):
            return None

        def impl(plant, y, v, out):
            kernel(
                plant.parent, plant.kind, plant.fm, plant.gravity, y, v, out, plant.wk, plant.acc
            )

        return impl


@overload(forward_dynamics, jit_options={"error_model": "numpy"})
def _compiled_forward_dynamics(plant, y, tau, out):
    if not _is_compiled(plant):
        return None

    def impl(plant, y, tau, out):
        A.aba(
            plant.parent,
            plant.kind,
            plant.fm,
            plant.gravity,
            y,
            tau,
            out,
            plant.wk,
            plant.acc,
            plant.ext,
        )

    return impl


_overload_compiled(inverse_dynamics, A.rnea)
