"""Benchmarks of modarm (``python -m bench`` or ``python bench/run.py``).

Each figure is measured in one run beside its reference (the plant floor, a naive
integrator, a fine-step solution) and printed with the ratio; the JSON record goes
to ``results/bench.json`` by default.
"""
