"""foamcouple: OpenFOAM gas (simpleFoam, k-epsilon) coupled to a Numba Lagrangian/DSMC particle tracker."""

import importlib as _importlib
import pkgutil as _pkgutil

from foamcouple import scenes as _scenes
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import Scene, load_scene, read_case_scene

# the scene kinds: every module of foamcouple/scenes/ registers its kind when imported (riser, pipe, box, ...)
for _module in _pkgutil.iter_modules(_scenes.__path__):
    _importlib.import_module(f"{_scenes.__name__}.{_module.name}")

__all__ = ["FoamcoupleError", "Scene", "load_scene", "read_case_scene"]
