"""Sub-commands of the ``modarm`` CLI, one module each (see :mod:`modarm.cli`)."""
