"""Without the ``[studies]`` extra (issue 33, item 8): sensitivity, --workers and --scheduler are one line that
names the missing package and ``pip install 'foamcouple[studies]'``, before any run (nothing is written);
doctor says the extra's packages are missing without failing for them."""

from __future__ import annotations

import importlib.abc
import sys

import pytest

from foamcouple import cli
from foamcouple.extras import INSTALL, STUDIES_PACKAGES

HIDDEN = {module for _, module, _ in STUDIES_PACKAGES}


class _Hide(importlib.abc.MetaPathFinder):
    """An import of the extra's packages fails as when they are not installed."""

    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in HIDDEN:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


@pytest.fixture
def without_studies(monkeypatch):
    for name in [n for n in sys.modules if n.partition(".")[0] in HIDDEN]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(sys, "meta_path", [_Hide(), *sys.meta_path])


@pytest.mark.parametrize(("argv", "needs"), [
    (["sensitivity", "box", "--samples", "2", "--vary", "collisions.restitution=0.8:0.99"],
     "sensitivity needs SALib"),
    (["study", "box", "--workers", "2", "--parcels", "100,200"], "--workers needs dask"),
    (["study", "box", "--scheduler", "tcp://127.0.0.1:8786"], "--scheduler needs dask"),
    (["validate", "--workers", "2"], "--workers needs dask"),
])
def test_a_verb_that_needs_the_extra_says_how_to_install_it(without_studies, tmp_path, monkeypatch, capsys,
                                                            argv, needs):
    monkeypatch.chdir(tmp_path)
    assert cli.main([*argv, "-o", "out"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"foamcouple: {needs}, which is not installed") and err.endswith(f"{INSTALL}\n"), err
    assert err.count("\n") == 1 and not (tmp_path / "out").exists()


def test_doctor_names_the_missing_extra_without_failing_for_it(without_studies, monkeypatch, capsys):
    from foamcouple import doctor

    real_version = doctor.metadata.version

    def version(distribution: str) -> str:
        if distribution in {d for d, _, _ in STUDIES_PACKAGES}:
            raise doctor.metadata.PackageNotFoundError(distribution)
        return real_version(distribution)

    monkeypatch.setattr(doctor.metadata, "version", version)
    assert doctor._packages()
    out = capsys.readouterr().out
    assert f"  [--] python SALib: not installed (the [studies] extra, for Saltelli sampling and Sobol' indices " \
           f"(foamcouple sensitivity)): {INSTALL}\n" in out, out
    assert "[ok] python numba" in out and "MISSING" not in out
