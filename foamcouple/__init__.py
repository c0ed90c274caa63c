"""foamcouple: OpenFOAM gas (simpleFoam, k-epsilon) coupled to a Numba Lagrangian/DSMC particle tracker."""

from foamcouple.errors import FoamcoupleError
from foamcouple.scene import Scene, load_scene, read_case_scene

__all__ = ["FoamcoupleError", "Scene", "load_scene", "read_case_scene"]
