"""The one dict of JIT flags for every Numba kernel (PySDM's ``impl_numba/conf.py``).

``cache=True`` keeps compiled kernels on disk so a second run starts tracking at once;
``error_model='numpy'`` lets a division by zero give inf/nan (which the callers check) instead of
raising inside a kernel; ``fastmath`` stays off so the analytic tests hold to round-off.
"""

JIT_FLAGS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy", boundscheck=False)
PARALLEL_JIT_FLAGS = {**JIT_FLAGS, "parallel": True}
