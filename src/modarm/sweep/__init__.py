"""Reconfiguration sweeps: the same controller on many assemblies.

Data path (each stage is a module you can call on its own):

    inventory (``inventory.py``) -> assemblies (``generator.py``) with their module
    library (``bundle.py``)

The runs themselves are a suite of the benchmark engine (:mod:`modarm.benchmark`,
``modarm sweep``: :func:`modarm.commands.sweep.sweep_suite`), stored in its results
database (:mod:`modarm.benchmark.store`).
"""
