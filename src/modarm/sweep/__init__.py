"""Reconfiguration sweeps: the same controller on many assemblies, on Dask.

Data path (each stage is a module you can call on its own):

    inventory (``inventory.py``) -> assemblies (``generator.py``) -> run tasks
    (``runs.py``) -> Dask engine (``engine.py``, work functions in ``work.py``)
    -> SQLite store (``store.py``) -> summary table and histogram (``report.py``)
"""
