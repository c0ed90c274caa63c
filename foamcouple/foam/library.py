"""Build foamcouple's compiled OpenFOAM pieces once, into foamcouple's cache directory: the ``particleSources``
fvOption library and the ``particleSimpleFoam`` solver.

Debian's openfoam package ships no headers and no wmake (DESIGN §2), so the build fetches the exact
matching source with ``apt-get source openfoam`` (needs ``dpkg-dev`` and a bookworm ``deb-src`` entry,
both set up by ``make system``), makes flat ``lnInclude`` directories of its headers (what
``wmakeLnInclude`` does) and compiles each target's C++ source (package data:
``foamcouple/data/templates/fvoption/particleSources``, ``foamcouple/data/templates/solver/particleSimpleFoam``)
with plain g++ and the flags in its ``Make.toml`` (``library = ...`` for a shared library, ``executable = ...``
for an application). Each target has its own stamp, the hash of its C++ source and the installed openfoam
version; a second ``build`` with both unchanged only checks, a change rebuilds that target alone.

    python -m foamcouple.foam.library build     # what ``make library`` runs (both targets)
    python -m foamcouple.foam.library path      # the library's directory (Allrun puts it on LD_LIBRARY_PATH)
    python -m foamcouple.foam.library bindir    # the solver's directory (Allrun puts it on PATH)

The cache directory (:func:`cache_root`; the library in ``fvoption/``, the solver in ``solver/``, the openfoam
source in ``openfoam-source/``) is ``$FOAMCOUPLE_CACHE`` when that is set; else ``.cache/`` of the source
checkout when foamcouple runs from one (``make library``, an editable install); else the user's cache,
``$XDG_CACHE_HOME/foamcouple`` (``~/.cache/foamcouple``), for a plain ``pip install``.

A case names the library by file name only (``libs ("libparticleSources.so")``) and the solver by name
(``application particleSimpleFoam``): the runner and the case's ``Allrun`` put :func:`library_dir` on
``LD_LIBRARY_PATH`` and :func:`solver_dir` on ``PATH``, so a case holds no path into the checkout and still
runs when copied elsewhere or when the checkout moves.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

from foamcouple import atomic, data
from foamcouple.errors import FoamcoupleError
from foamcouple.user_cache import user_cache_dir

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
    return user_cache_dir()


OPENFOAM_SOURCE_DIR = cache_root() / "openfoam-source"
LN_INCLUDE_DIR = cache_root() / "lnInclude"
FIX = "run 'make library'" if in_checkout() else "run 'python -m foamcouple.foam.library build'"


@dataclass(frozen=True)
class Target:
    """One compiled piece: its C++ source directory (with ``Make.toml``) and its directory in the cache."""

    what: str  #: how messages name it ("the particleSources fvOption library")
    source_dir: Path
    cache_dir: Path

    @property
    def stamp_file(self) -> Path:
        return self.cache_dir / "stamp.json"

    def description(self) -> dict:
        return tomllib.loads((self.source_dir / "Make.toml").read_text())

    @property
    def is_executable(self) -> bool:
        return "executable" in self.description()

    def output_file(self) -> Path:
        desc = self.description()
        return self.cache_dir / (desc["executable"] if "executable" in desc else desc["library"])

    def source_hash(self) -> str:
        """Hash of everything that goes into the build: the C++ files and the build description."""
        digest = hashlib.sha256()
        for path in sorted(self.source_dir.iterdir()):
            if path.is_file():
                digest.update(path.name.encode() + b"\0" + path.read_bytes())
        return digest.hexdigest()

    def read_stamp(self) -> dict | None:
        """What the last successful build recorded (source hash, openfoam version, output path)."""
        try:
            return json.loads(self.stamp_file.read_text())
        except (OSError, json.JSONDecodeError):
            return None


FVOPTION = Target("the particleSources fvOption library", data.TEMPLATES_DIR / "fvoption" / "particleSources",
                  cache_root() / "fvoption")
SOLVER = Target("the particleSimpleFoam solver", data.TEMPLATES_DIR / "solver" / "particleSimpleFoam",
                cache_root() / "solver")
TARGETS = (FVOPTION, SOLVER)

# The fvOption's names, kept for the callers that predate the solver.
SOURCE_DIR = FVOPTION.source_dir
CACHE_DIR = FVOPTION.cache_dir
STAMP = FVOPTION.stamp_file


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


def source_hash(target: Target = FVOPTION) -> str:
    return target.source_hash()


def read_stamp(target: Target = FVOPTION) -> dict | None:
    return target.read_stamp()


def library_file() -> Path:
    return FVOPTION.output_file()


def solver_file() -> Path:
    return SOLVER.output_file()


def is_current(target: Target = FVOPTION) -> bool:
    """The target is built, from this source, for the installed openfoam."""
    stamp = read_stamp(target)
    return (
        stamp is not None
        and target.output_file().is_file()
        and stamp.get("source_hash") == source_hash(target)
        and stamp.get("openfoam_version") == openfoam_version()
    )


def built_path(target: Target) -> Path:
    """Absolute path of the target's current build; raises with the fix."""
    if not target.output_file().is_file():
        raise FoamcoupleError(f"{target.what} is not built: {FIX}")
    if not is_current(target):
        raise FoamcoupleError(f"{target.what} is out of date (source or openfoam changed): {FIX}")
    return target.output_file().resolve()


def library_path() -> Path:
    """Absolute path of the built library (its file name goes into controlDict's ``libs``); raises with the fix."""
    return built_path(FVOPTION)


def library_dir() -> Path:
    """Directory of the current built library (for ``LD_LIBRARY_PATH``); raises with the fix."""
    return library_path().parent


def solver_dir() -> Path:
    """Directory of the current built particleSimpleFoam (for ``PATH``); raises with the fix."""
    return built_path(SOLVER).parent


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
    target = LN_INCLUDE_DIR / tree.name / library.replace("/", "_")
    if target.is_dir():
        return target
    staging = target.with_name(target.name + f".{os.getpid()}.tmp")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    for path in sorted((tree / "src" / library).rglob("*")):
        if path.suffix in (".H", ".C", ".hxx", ".h") and path.is_file() and "lnInclude" not in path.parts:
            link = staging / path.name
            if not link.exists():
                link.symlink_to(path.resolve())
    try:
        staging.rename(target)
    except OSError:  # a parallel build made it first
        shutil.rmtree(staging, ignore_errors=True)
    return target


def build_target(target: Target, force: bool = False) -> Path:
    """Compile one target unless its stamp says it is current; returns its absolute path."""
    out = target.output_file()
    if not force and is_current(target):
        print(f"foamcouple: {target.what} is up to date ({out})")
        return out.resolve()
    version = openfoam_version()
    if version is None:
        raise FoamcoupleError("the Debian package openfoam is not installed: run 'make system'")
    if shutil.which("g++") is None:
        raise FoamcoupleError("g++ not found: run 'make system'")
    desc = target.description()
    tree = fetch_openfoam_source()
    includes = [f"-I{_ln_include(tree, lib)}" for lib in desc.get("include_libraries", [])]
    includes += [f"-I{tree / 'src' / src}" for src in desc.get("include_source_dirs", [])]
    target.cache_dir.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".{os.getpid()}.tmp")
    sources = [str(target.source_dir / name) for name in desc["sources"]]
    print(f"foamcouple: compiling {out.name} for openfoam {version}")
    _run(["g++", *desc["cxxflags"], f"-I{target.source_dir}", *includes, *sources, "-o", str(tmp), *desc["ldflags"]],
         target.source_dir, f"g++ build of {target.what}")
    os.replace(tmp, out)
    atomic.write_json(target.stamp_file, {"source_hash": source_hash(target), "openfoam_version": version,
                                          "output": str(out)})
    return out.resolve()


def build(force: bool = False) -> Path:
    """Compile every target that is not current (the fvOption library, then the solver); returns the library's
    absolute path."""
    paths = [build_target(target, force) for target in TARGETS]
    return paths[0]


def main(argv: list[str]) -> int:
    usage = argv not in (["build"], ["build", "--force"], ["path"], ["bindir"])
    if usage:
        print("usage: python -m foamcouple.foam.library build [--force] | path | bindir", file=sys.stderr)
        return 2
    try:
        if argv == ["path"]:
            print(library_dir())
        elif argv == ["bindir"]:
            print(solver_dir())
        else:
            build(force="--force" in argv)
    except FoamcoupleError as exc:
        print(f"foamcouple: {exc}", file=sys.stderr)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
