"""``simulate_fast``: :func:`modarm.sim.simulate` on the FAST backend."""

from __future__ import annotations

import dataclasses

from modarm.sim.config import Backend, SimulationConfig


def simulate_fast(
    plant: object,
    controller: object,
    q0: object,
    qd0: object | None = None,
    config: SimulationConfig | None = None,
    **kwargs: object,
) -> object:
    """:func:`modarm.sim.simulate` with ``config.backend = Backend.FAST``.

    Same arguments and result (:class:`modarm.results.SimulationResult`) as simulate.
    """
    import modarm.fast  # noqa: F401  (registers the backend)
    from modarm.sim import simulate

    cfg = config if config is not None else SimulationConfig()
    cfg = dataclasses.replace(cfg, backend=Backend.FAST)
    return simulate(plant, controller, q0, qd0, cfg, **kwargs)
