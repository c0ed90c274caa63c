"""The provenance block of summary.json (issue 15, item 7): what it records, and that an unknown is None, never
an error (not a checkout, a package inside somebody else's repository, no git, not installed)."""

from __future__ import annotations

import hashlib
import importlib.metadata
import subprocess
from pathlib import Path

import pytest

from foamcouple import provenance
from foamcouple.scene import load_scene


def _git(repo: Path, *args: str) -> str:
    done = subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@example.org", *args],
                          capture_output=True, text=True, check=True)
    return done.stdout.strip()


@pytest.fixture
def checkout(tmp_path, monkeypatch) -> Path:
    """A git work tree with a committed foamcouple/ package, which provenance takes for its own."""
    package = tmp_path / "repo" / "foamcouple"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("# a package\n")
    _git(package.parent, "init", "-q")
    _git(package.parent, "add", ".")
    _git(package.parent, "commit", "-q", "-m", "one")
    monkeypatch.setattr(provenance, "PACKAGE_DIR", package.resolve())
    return package.parent


def test_a_clean_checkout_gives_its_commit(checkout):
    assert provenance.git_state() == (_git(checkout, "rev-parse", "HEAD"), False)


def test_a_changed_tracked_file_is_dirty_an_untracked_one_is_not(checkout):
    (checkout / "foamcouple" / "notes.txt").write_text("untracked\n")
    assert provenance.git_state()[1] is False
    (checkout / "foamcouple" / "__init__.py").write_text("# edited\n")
    assert provenance.git_state()[1] is True


def test_a_package_inside_another_repository_has_no_commit(tmp_path, monkeypatch):
    site = tmp_path / "project" / "venv" / "site-packages" / "foamcouple"
    site.mkdir(parents=True)
    _git(tmp_path / "project", "init", "-q")
    monkeypatch.setattr(provenance, "PACKAGE_DIR", site.resolve())
    assert provenance.git_state() == (None, None)


def test_no_checkout_and_no_git_give_none(tmp_path, monkeypatch):
    package = tmp_path / "foamcouple"
    package.mkdir()
    monkeypatch.setattr(provenance, "PACKAGE_DIR", package.resolve())
    assert provenance.git_state() == (None, None)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))  # no git at all
    assert provenance.git_state() == (None, None)
    block = provenance.provenance(load_scene("box"), None)
    assert block["git_commit"] is None and block["git_dirty"] is None


def test_not_installed_gives_no_version(monkeypatch):
    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)
    monkeypatch.setattr(importlib.metadata, "version", missing)
    assert provenance.foamcouple_version() is None


def test_the_block_records_the_scene_openfoam_and_machine():
    scene = load_scene("riser", ["particles.parcels=300"])
    block = provenance.provenance(scene, "1912.200626-1+b1")
    assert block["scene_sha256"] == hashlib.sha256(scene.to_toml().encode()).hexdigest()
    assert block["scene_sha256"] != provenance.scene_sha256(load_scene("riser", ["particles.parcels=301"]))
    assert block["openfoam_version"] == "1912.200626-1+b1"
    assert set(block["machine"]) == {"node", "cpu_count", "python_version"}
    assert block["date_utc"].endswith("+00:00")
