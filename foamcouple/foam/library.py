"""Build the ``particleSources`` fvOption library once, into foamcouple's cache directory.

Debian's openfoam package ships no headers and no wmake (DESIGN §2), so the build fetches the exact
matching source with ``apt-get source openfoam`` (needs ``dpkg-dev`` and a bookworm ``deb-src`` entry,
both set up by ``make system``), makes flat ``lnInclude`` directories of its headers (what
``wmakeLnInclude`` does) and compiles the fvOption's C++ source (package data,
``foamcouple/data/templates/fvoption/particleSources``) with plain g++ and the flags in ``Make.toml``. A stamp
records the hash of the C++ source and the installed openfoam version; a second ``build`` with both unchanged
only checks.

    python -m foamcouple.foam.library build     # what ``make library`` runs
    python -m foamcouple.foam.library path      # the library's directory (Allrun puts it on LD_LIBRARY_PATH)

The cache directory (:func:`cache_root`; the library in ``fvoption/``, the openfoam source in
``openfoam-source/``) is ``$FOAMCOUPLE_CACHE`` when that is set; else ``.cache/`` of the source checkout
when foamcouple runs from one (``make library``, an editable install); else the user's cache,
``$XDG_CACHE_HOME/foamcouple`` (``~/.cache/foamcouple``), for a plain ``pip install``.

A case names the library by file name only (``libs ("libparticleSources.so")``): the runner and the
case's ``Allrun`` put :func:`library_dir` on ``LD_LIBRARY_PATH``, so a case holds no path into the
checkout and still runs when copied elsewhere or when the checkout moves.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

from foamcouple import atomic, data
from foamcouple.errors import FoamcoupleError

#: The directory above the package: the source checkout, or site-packages for a plain install.
ROOT = Path(__file__).resolve().parents[2]
CACHE_ENV = "FOAMCOUPLE_CACHE"


def in_checkout() -> bool:
    """True when foamcouple runs from its source checkout (editable install, ``python -m`` in the tree)."""
    return (ROOT / "pyproject.toml").is_file() and (ROOT / "Makefile").is_file() and (ROOT / "foamcouple").is_dir()


def cache_root() -> Path:
    """``$FOAMCOUPLE_CACHE``, else the checkout's ``.cache/``, else ``$XDG_CACHE_HOME/foamcouple``."""
    override = os.environ.get(CACHE_ENV)
    if override:
        return Path(override).expanduser().resolve()
    if in_checkout():
        return ROOT / ".cache"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
    return base / "foamcouple"


SOURCE_DIR = data.TEMPLATES_DIR / "fvoption" / "particleSources"
CACHE_DIR = cache_root() / "fvoption"
OPENFOAM_SOURCE_DIR = cache_root() / "openfoam-source"
STAMP = CACHE_DIR / "stamp.json"
FIX = "run 'make library'" if in_checkout() else "run 'python -m foamcouple.foam.library build'"


def openfoam_version() -> str | None:
    """The installed Debian openfoam package version (e.g. ``1912.200626-1+b1``), or None."""
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "openfoam"], capture_output=True, text=True)
    except FileNotFoundError:
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def _source_version() -> str:
    """The source package version that built the installed binaries (a binNMU '+b1' has none of its own)."""
    out = subprocess.run(["dpkg-query", "-W", "-f=${source:Version}", "openfoam"], capture_output=True, text=True)
    return out.stdout.strip()


def _build_description() -> dict:
    return tomllib.loads((SOURCE_DIR / "Make.toml").read_text())


def source_hash() -> str:
    """Hash of everything that goes into the build: the C++ files and the build description."""
    digest = hashlib.sha256()
    for path in sorted(SOURCE_DIR.iterdir()):
        if path.is_file():
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def library_file() -> Path:
    return CACHE_DIR / _build_description()["library"]


def read_stamp() -> dict | None:
    """What the last successful build recorded (source hash, openfoam version, library path)."""
    try:
        return json.loads(STAMP.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def is_current() -> bool:
    stamp = read_stamp()
    return (
        stamp is not None
        and library_file().is_file()
        and stamp.get("source_hash") == source_hash()
        and stamp.get("openfoam_version") == openfoam_version()
    )


def library_path() -> Path:
    """Absolute path of the built library, for ``libs (...)`` in controlDict; raises with the fix."""
    if not library_file().is_file():
        raise FoamcoupleError(f"the particleSources fvOption library is not built: {FIX}")
    if not is_current():
        raise FoamcoupleError(f"the particleSources fvOption library is out of date (source or openfoam changed): {FIX}")
    return library_file().resolve()


def library_dir() -> Path:
    """Directory of the current built library (for ``LD_LIBRARY_PATH``); raises with the fix."""
    return library_path().parent


def _run(cmd: list[str], cwd: Path, what: str) -> None:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = " | ".join((proc.stderr or proc.stdout).strip().splitlines()[-3:])
        raise FoamcoupleError(f"{what} failed ({tail})")


def fetch_openfoam_source() -> Path:
    """The unpacked openfoam source tree of the installed version (``apt-get source``, cached)."""
    version = _source_version()
    if not version:
        raise FoamcoupleError("the Debian package openfoam is not installed: run 'make system'")
    upstream = version.split(":")[-1].rsplit("-", 1)[0]
    tree = OPENFOAM_SOURCE_DIR / f"openfoam-{upstream}"
    if (tree / "src" / "OpenFOAM").is_dir():
        return tree
    OPENFOAM_SOURCE_DIR.mkdir(parents=True, exist_ok=True)
    print(f"foamcouple: fetching the openfoam {version} source (apt-get source, ~45 MB)")
    _run(["apt-get", "source", "-q", f"openfoam={version}"], OPENFOAM_SOURCE_DIR,
         "apt-get source openfoam (needs dpkg-dev and a deb-src entry: run 'make system')")
    if not (tree / "src" / "OpenFOAM").is_dir():
        raise FoamcoupleError(f"apt-get source openfoam did not unpack {tree}")
    return tree


def _ln_include(tree: Path, library: str) -> Path:
    """A flat directory of links to every header/template of ``src/<library>`` (wmakeLnInclude's job)."""
    target = CACHE_DIR / "lnInclude" / tree.name / library.replace("/", "_")
    if target.is_dir():
        return target
    staging = target.with_name(target.name + ".tmp")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    for path in sorted((tree / "src" / library).rglob("*")):
        if path.suffix in (".H", ".C", ".hxx", ".h") and path.is_file() and "lnInclude" not in path.parts:
            link = staging / path.name
            if not link.exists():
                link.symlink_to(path.resolve())
    staging.rename(target)
    return target


def build(force: bool = False) -> Path:
    """Compile the library unless the stamp says it is current; returns its absolute path."""
    if not force and is_current():
        print(f"foamcouple: fvOption library is up to date ({library_file()})")
        return library_file().resolve()
    version = openfoam_version()
    if version is None:
        raise FoamcoupleError("the Debian package openfoam is not installed: run 'make system'")
    if shutil.which("g++") is None:
        raise FoamcoupleError("g++ not found: run 'make system'")
    desc = _build_description()
    tree = fetch_openfoam_source()
    includes = [f"-I{_ln_include(tree, lib)}" for lib in desc["include_libraries"]]
    CACHE_DIR.mkdir(parents=True, exist_ok=True)
    out = library_file()
    tmp = out.with_name(out.name + f".{os.getpid()}.tmp")
    sources = [str(SOURCE_DIR / name) for name in desc["sources"]]
    print(f"foamcouple: compiling {out.name} for openfoam {version}")
    _run(["g++", *desc["cxxflags"], f"-I{SOURCE_DIR}", *includes, *sources, "-o", str(tmp), *desc["ldflags"]],
         SOURCE_DIR, "g++ build of the particleSources fvOption")
    os.replace(tmp, out)
    atomic.write_json(STAMP, {"source_hash": source_hash(), "openfoam_version": version, "library": str(out)})
    return out.resolve()


def main(argv: list[str]) -> int:
    usage = argv not in (["build"], ["build", "--force"], ["path"])
    if usage:
        print("usage: python -m foamcouple.foam.library build [--force] | path", file=sys.stderr)
        return 2
    try:
        if argv == ["path"]:
            print(library_dir())
        else:
            build(force="--force" in argv)
    except FoamcoupleError as exc:
        print(f"foamcouple: {exc}", file=sys.stderr)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
