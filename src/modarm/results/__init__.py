"""Results (after the simulation): the result type, its files, the figures."""
