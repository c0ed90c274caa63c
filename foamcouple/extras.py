"""The optional ``[studies]`` extra (issue 33, item 8): Dask (``distributed``, with bokeh for its dashboard)
and SALib are installed only with ``pip install 'foamcouple[studies]'`` (``make venv`` in the checkout).

A plain install runs setup, run, post, study and validate in this process; ``foamcouple sensitivity`` (SALib)
and ``--workers`` / ``--scheduler`` (Dask) need the extra, and without it are a one-line error that names the
missing package and the install, before any run starts.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from foamcouple.errors import FoamcoupleError

#: how to install the extra, as every message about it says
INSTALL = "pip install 'foamcouple[studies]' (in the checkout: make venv)"
#: (distribution, module, what needs it): the extra's packages, as doctor lists them
STUDIES_PACKAGES = (
    ("dask", "dask", "study, validate and sensitivity on --workers / --scheduler"),
    ("distributed", "distributed", "the Dask cluster those run on"),
    ("bokeh", "bokeh", "the Dask dashboard (distributed serves it only with bokeh)"),
    ("SALib", "SALib", "Saltelli sampling and Sobol' indices (foamcouple sensitivity)"),
)


def require(module: str, needed_by: str) -> ModuleType:
    """``module`` imported, or a :class:`FoamcoupleError` saying that ``needed_by`` needs it and how to install
    the extra (the package that did not import is named: ``module`` itself or one of its dependencies)."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        missing = exc.name or module
        raise FoamcoupleError(f"{needed_by} needs {module.split('.')[0]}, which is not installed (no module "
                              f"named '{missing}'): {INSTALL}") from None
