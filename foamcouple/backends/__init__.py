"""Compute backends. Only ``foamcouple.backends.numba`` imports numba (STYLE point 1)."""
