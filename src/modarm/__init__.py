"""modarm: modular, reconfigurable robot manipulators.

Data path (each arrow is a function you can call on its own):

    module library -> assembly -> robot (URDF + Pinocchio plant)
        -> decomposition / controller -> simulation -> results -> plots and viewer

The method is "Decentralized Adaptive Fuzzy Control for Reconfigurable
Manipulators"; equation numbers in docstrings refer to that paper.
"""

__version__ = "0.1.0"
