"""The one Dask connection of the engine: a LocalCluster of worker processes, or a scheduler
given by its address (``modarm benchmark``, ``modarm sweep``, ``modarm study ...``
``--scheduler ADDRESS``)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from modarm.errors import SchedulerUnreachableError, SweepConfigError

DEFAULT_CONNECT_TIMEOUT = 5.0
"""[s] how long :func:`connect` waits for a scheduler given by its address."""

LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
"""Dask configuration of the LocalCluster's workers that :func:`connect` starts (an external
scheduler's workers keep their own)."""


@contextmanager
def connect(
    scheduler: str | None = None, *, workers: int = 2, timeout: float = DEFAULT_CONNECT_TIMEOUT
) -> Iterator[object]:
    """A Dask client: a new LocalCluster (``workers`` processes, 1 thread each) or ``scheduler``.

    The cluster (if created here) and the client are closed on exit.

    Args:
        scheduler: address of an existing scheduler ("tcp://host:8786"), or None.
        workers: number of local worker processes (ignored with ``scheduler``).
        timeout: connect timeout for ``scheduler`` [s].

    Raises:
        SchedulerUnreachableError: ``scheduler`` does not answer within ``timeout``.
        SweepConfigError: ``workers`` < 1.
    """
    import dask
    from distributed import Client, LocalCluster

    if scheduler is None:
        if workers < 1:
            raise SweepConfigError(f"--workers must be >= 1, got {workers}")
        # scheduler and dashboard on loopback only; the dashboard on a free port, so
        # that several suites (or test runs) never fight over 8787. The workers'
        # statistical profiler is off (each Nanny hands its worker process the config of
        # its creation, and the cluster may create a Nanny for a replacement worker at any
        # time: so for the cluster's whole life): it samples every thread every 10 ms,
        # ~1.5 % of a core per idle worker, and nothing of the engine reads it.
        with dask.config.set(LOCAL_WORKER_CONFIG):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address="127.0.0.1:0",
            )
            try:
                client = Client(cluster)
                try:
                    yield client
                finally:
                    client.close()
            finally:
                cluster.close()
        return
    try:
        client = Client(scheduler, timeout=timeout)
    except Exception as err:  # noqa: BLE001 - refused, timed out, bad address, or not Dask
        # (a non-Dask server answering the handshake makes distributed fail in odd ways,
        # e.g. MemoryError on a garbage frame length): all mean "no scheduler there"
        raise SchedulerUnreachableError(
            f"Dask scheduler '{scheduler}' is unreachable within {timeout:g} s "
            f"({type(err).__name__}: {str(err)[:200]}); start one with `dask scheduler` "
            "or omit --scheduler to use a local cluster"
        ) from err
    try:
        yield client
    finally:
        client.close()
