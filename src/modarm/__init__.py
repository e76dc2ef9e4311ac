"""modarm: modular, reconfigurable robot manipulators.

Data path (each arrow is a function you can call on its own):

    module library -> assembly -> robot (URDF + Pinocchio plant)
        -> decomposition / controller -> simulation -> results -> plots and viewer

    modarm.modules -> modarm.assembly -> modarm.plant -> modarm.decomposition | modarm.control
        -> modarm.sim -> modarm.results -> modarm.viewer; modarm.sweep, modarm.studio and
        modarm.commands on top; modarm.util and modarm.errors under everything (the guide's
        "Data path", docs/guide/development.md, lists each package; tests/test_layers.py keeps
        imports pointing down).

The method is "Decentralized Adaptive Fuzzy Control for Reconfigurable
Manipulators"; equation numbers in docstrings refer to that paper.
"""

__version__ = "0.1.0"
