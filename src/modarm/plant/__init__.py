"""Robot and plant (third step): rigid-body dynamics of eq. (1) from Pinocchio and compiled
(the articulated-body algorithm and RNEA in numba, :mod:`modarm.plant.aba`), joint friction,
joint limits, URDF joint types, MuJoCo as a second physics engine."""
