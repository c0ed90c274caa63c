"""The gas at a parcel by name (``particles.gas_interpolation``): how the move kernel reads the cell values of the
gas (:mod:`foamcouple.gas_field`) at a parcel's position (:func:`foamcouple.backends.numba.move.gas_at`).

* ``conservative`` — the mean velocity is the divergence-free field of the finite-volume cells (Pollock 1988,
  Ground Water 26, 743-750: the face-flux interpolation, here in cylindrical form): u_z linear in z between a ring
  cell's axial-face velocities, r u_r from continuity summed from the axis, so (1/r) d(r u_r)/dr + du_z/dz = 0 in
  every cell; sigma = sqrt(2k/3), T_L and the gas volume fraction bilinear between cell centres (the move kernel's
  docstring gives the construction).
* ``cell`` — the values of the parcel's cell, constant over it.
"""

from __future__ import annotations

from foamcouple.registry import Registry

GAS_INTERPOLATIONS = Registry("gas interpolation", "particles.gas_interpolation")
GAS_INTERPOLATIONS.register("conservative", code=1, doc="divergence-free velocity (Pollock 1988), bilinear k, T_L")
GAS_INTERPOLATIONS.register("cell", code=0, doc="the values of the parcel's cell")
