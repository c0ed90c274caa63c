"""foamcouple: OpenFOAM gas (simpleFoam, k-epsilon) coupled to a Numba Lagrangian/DSMC particle tracker."""

import importlib as _importlib
import pkgutil as _pkgutil

from foamcouple import scenes as _scenes
from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import Scene, load_scene

#: the version, its one source: pyproject.toml reads it (setuptools' dynamic version, without importing)
__version__ = "0.1.0"

# the scene kinds: every module of foamcouple/scenes/ registers its kind when imported (riser, pipe, box, ...)
for _module in _pkgutil.iter_modules(_scenes.__path__):
    _importlib.import_module(f"{_scenes.__name__}.{_module.name}")

__all__ = ["Case", "FoamcoupleError", "Scene", "__version__", "load_scene"]
