"""foamcouple's package data, shipped in the wheel (``pyproject.toml``: ``[tool.setuptools.package-data]``):

- ``cases/*.toml``: the built-in scenes (``foamcouple setup riser``);
- ``templates/openfoam/``: the OpenFOAM dictionary templates (``common/``, then one directory per kind);
- ``templates/fvoption/particleSources/``: the C++ source of the fvOption (``python -m foamcouple.foam.library
  build`` compiles it into the cache, see :mod:`foamcouple.foam.library`).

Found through :mod:`importlib.resources`, so an editable checkout and a plain ``pip install .`` read the same
files; both install the package as a directory, so the resources are real paths.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def data_path(*parts: str) -> Path:
    """The path of a piece of package data (``data_path("cases")``, ``data_path("templates", "openfoam")``)."""
    return Path(str(files(__name__).joinpath(*parts)))


CASES_DIR = data_path("cases")
TEMPLATES_DIR = data_path("templates")
