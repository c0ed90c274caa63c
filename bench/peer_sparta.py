"""The DSMC peer: SPARTA's own bench ``in.collide``, built from its public source and timed in CPU time.

SPARTA (https://github.com/sparta/sparta) is never vendored or downloaded here: the bench takes a source that
is at hand (:func:`resolve_source`), ``SPARTA_SRC`` or ``--sparta-src``, which may be

- a checkout or an extracted tree (a directory with ``src/sparta.cpp``): keyed by the SHA-256 of the files
  copied (``src/`` without build products, ``bench/``), so an edited tree builds anew;
- a git directory (bare, or a checkout's ``.git``): keyed by its ``HEAD`` commit and extracted with ``git
  archive HEAD src bench`` (only those paths: a mirror may lack the large files elsewhere in the tree).

:func:`build` copies or extracts it into ``<cache>/peers/sparta-<key>/`` (``<cache>``: ``$FOAMCOUPLE_CACHE``,
else the checkout's ``.cache/``, as for the compiled library) and runs SPARTA's own serial build, ``make
serial`` in ``src/`` (``MAKE/Makefile.serial``: g++ ``-O3``, the STUBS MPI library), once: a directory whose
``build.json`` names the same key is reused.

:func:`run_collide` runs ``bench/in.collide`` unchanged but for two lines: the timed run's ``run 100`` becomes
``run <steps>``, and with ``reorder`` a ``global particle/reorder <reorder>`` before the first run (SPARTA then
reorders its particles in memory by cell every ``reorder`` steps). Its variables ``x``, ``y``, ``z`` are the
grid (10 particles per cell); the input first runs 30 steps at 10 Δt to disorder the particles, then the timed
run. Timing, CPU time of the SPARTA process during the timed run: its user + system time read from
``/proc/<pid>/stat`` (10 ms ticks) when it prints the timed run's ``Step`` header (its output line-buffered by
``stdbuf -oL``), subtracted from its whole CPU time, the ``resource.getrusage(RUSAGE_CHILDREN)`` difference
around its ``wait()`` (what follows the loop, its summary and exit, is inside: milliseconds). SPARTA's own
``Loop time`` and its per-section breakdown (Move, Coll, Sort, Comm, Modify, Output, Other: the average
column) are wall time (``MPI_Wtime``, ``gettimeofday`` in STUBS) and are kept beside it, in ns per
particle-step.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import resource
import shutil
import subprocess
import tarfile
from dataclasses import dataclass
from pathlib import Path

from foamcouple.foam.library import cache_root

SOURCE_ENV = "SPARTA_SRC"
HOW_TO = (f"SPARTA's source is not at hand: git clone https://github.com/sparta/sparta, then "
          f"{SOURCE_ENV}=/path/to/sparta make bench-peers (a checkout, an extracted tree or a git dir; built once "
          f"into the cache's peers/)")
BINARY = Path("src") / "spa_serial"
#: the files of ``bench/`` that ``in.collide`` reads
BENCH_FILES = ("in.collide", "ar.species", "ar.vss")
#: SPARTA's timing breakdown, in its order
SECTIONS = ("Move", "Coll", "Sort", "Comm", "Modify", "Output", "Other")
#: the section of SPARTA's breakdown that does the work of each phase of the matched box (Output: its statistics)
BOX_SECTIONS = {"move": "Move", "sort": "Sort", "collide": "Coll", "statistics": "Output"}
_SECTION = re.compile(r"^(" + "|".join(SECTIONS) + r")\s*\|([^|]*)\|([^|]*)\|")
_LOOP = re.compile(r"^Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) particles")
_COLLISIONS = re.compile(r"^Collisions/particle/step: (\S+)")
_RUN = re.compile(r"^run\s+\d+", re.MULTILINE)
_BUILT_BY_US = ("Obj_*", "spa_*", "*.o", "*.a", "*.d", "style_*.h", "Makefile.package", "Makefile.package.settings")


class SpartaUnavailable(Exception):
    """SPARTA cannot be built or run here; the message says why and how to provide it."""


@dataclass(frozen=True)
class SpartaSource:
    """Where SPARTA's source is, how it is read (``tree`` or ``git``), its cache key and commit (if known)."""

    path: Path
    kind: str
    key: str
    commit: str | None


def resolve_source(spec: str | os.PathLike | None = None) -> SpartaSource:
    """The source named by ``spec``, else by ``$SPARTA_SRC`` (module docstring); SpartaUnavailable if none."""
    spec = spec or os.environ.get(SOURCE_ENV)
    if not spec:
        raise SpartaUnavailable(f"{HOW_TO} ({SOURCE_ENV} is not set)")
    path = Path(spec).expanduser().resolve()
    if (path / "src" / "sparta.cpp").is_file():
        commit = _git(["-C", str(path), "rev-parse", "HEAD"]) if (path / ".git").exists() else None
        return SpartaSource(path, "tree", "tree-" + _tree_digest(path)[:12], commit)
    commit = _git([f"--git-dir={path}", "rev-parse", "--verify", "HEAD^{commit}"])
    if commit and _git([f"--git-dir={path}", "cat-file", "-t", "HEAD:src/sparta.cpp"]) == "blob":
        return SpartaSource(path, "git", commit[:12], commit)
    raise SpartaUnavailable(f"{HOW_TO} ({path} holds neither src/sparta.cpp nor a git repository with it)")


def built(source: SpartaSource) -> Path | None:
    """The cached serial binary for ``source`` if it is built, else None."""
    home = cache_root() / "peers" / f"sparta-{source.key}"
    stamp = home / "build.json"
    if (home / BINARY).is_file() and stamp.is_file() and json.loads(stamp.read_text()).get("key") == source.key:
        return home / BINARY
    return None


def build(source: SpartaSource, *, jobs: int | None = None) -> Path:
    """SPARTA's serial binary for ``source``, built once into the cache (module docstring)."""
    binary = built(source)
    if binary is not None:
        return binary
    home = cache_root() / "peers" / f"sparta-{source.key}"
    for tool in ("make", "g++"):
        if shutil.which(tool) is None:
            raise SpartaUnavailable(f"{tool} is not installed (SPARTA's serial build needs make and g++)")
    partial = home.with_name(home.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    _copy_source(source, partial)
    log = partial / "build.log"
    with log.open("w") as out:
        done = subprocess.run(["make", f"-j{jobs or os.cpu_count() or 1}", "serial"], cwd=partial / "src",
                              stdout=out, stderr=subprocess.STDOUT, check=False)
    if done.returncode != 0 or not (partial / BINARY).is_file():
        last = log.read_text(errors="replace").strip().splitlines()[-1:] or [""]
        raise SpartaUnavailable(f"SPARTA's make serial failed (log {log}): {last[0][:200]}")
    (partial / "build.json").write_text(json.dumps({"key": source.key, "commit": source.commit,
                                                    "source": str(source.path), "kind": source.kind}) + "\n")
    shutil.rmtree(home, ignore_errors=True)
    partial.rename(home)
    return home / BINARY


def collide_input(text: str, steps: int, reorder: int = 0) -> str:
    """``in.collide``'s text with its timed (last) run set to ``steps`` steps and, with ``reorder``, SPARTA's
    ``global particle/reorder`` before its first run."""
    runs = list(_RUN.finditer(text))
    if not runs:
        raise SpartaUnavailable("in.collide has no run command")
    last = runs[-1]
    text = f"{text[:last.start()]}run {steps}{text[last.end():]}"
    if reorder:
        first = runs[0].start()
        text = f"{text[:first]}global particle/reorder {reorder}\n{text[first:]}"
    return text


def run_collide(binary: Path, grid: tuple[int, int, int], steps: int, *, reorder: int = 0,
                work: Path | None = None) -> dict:
    """One ``in.collide`` run on ``grid`` cells (10 particles each) with ``steps`` timed steps (module docstring).

    Returns ``particles``, ``steps``, ``reorder``, ``grid``; ``cpu_s`` (the timed run, CPU) and ``loop_s`` (its
    wall ``Loop time``); ``rate_cpu`` and ``rate_wall`` (particle-steps/s); ``ns_wall`` (ns per particle-step by
    section of SPARTA's breakdown, wall); ``collisions_per_particle_step``."""
    if shutil.which("stdbuf") is None:
        raise SpartaUnavailable("stdbuf (coreutils) is needed to read SPARTA's CPU time at its timed run")
    home = binary.parents[1]
    work = work or home / "run"
    work.mkdir(parents=True, exist_ok=True)
    for name in BENCH_FILES[1:]:
        shutil.copyfile(home / "bench" / name, work / name)
    text = collide_input((home / "bench" / BENCH_FILES[0]).read_text(), steps, reorder)
    (work / "in.collide").write_text(text)
    timed_header = len(_RUN.findall(text))  # the timed run is the last: its Step header is the last printed
    x, y, z = grid
    command = ["stdbuf", "-oL", str(binary), "-in", "in.collide", "-var", "x", str(x), "-var", "y", str(y),
               "-var", "z", str(z), "-log", "none", "-echo", "none"]
    before = _children_cpu()
    lines, headers, cpu_at_start = [], 0, None
    with subprocess.Popen(command, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as proc:
        for line in proc.stdout:
            lines.append(line.rstrip("\n"))
            if line.startswith("Step "):
                headers += 1
                if headers == timed_header:
                    cpu_at_start = _process_cpu(proc.pid)
        proc.wait()
    cpu_total = _children_cpu() - before
    if proc.returncode != 0 or cpu_at_start is None:
        raise SpartaUnavailable(f"SPARTA in.collide failed (exit {proc.returncode}): {' | '.join(lines[-3:])}")
    figures = {**_parse(lines), "reorder": reorder, "grid": list(grid), "cpu_s": cpu_total - cpu_at_start}
    if figures["cpu_s"] <= 0.0:
        raise SpartaUnavailable(f"SPARTA's timed run took {figures['cpu_s']:.3f} s of CPU time: too short to time")
    particle_steps = figures["particles"] * figures["steps"]
    return {**figures, "rate_cpu": particle_steps / figures["cpu_s"], "rate_wall": particle_steps / figures["loop_s"]}


def _parse(lines: list[str]) -> dict:
    """The timed (last) run's Loop time, breakdown and collision rate from SPARTA's output."""
    loops = [index for index, line in enumerate(lines) if _LOOP.match(line)]
    if not loops:
        raise SpartaUnavailable("SPARTA printed no Loop time: " + " | ".join(lines[-3:]))
    loop = _LOOP.match(lines[loops[-1]])
    particles, steps = int(loop.group(3)), int(loop.group(2))
    sections, collisions = {}, None
    for line in lines[loops[-1]:]:
        if match := _SECTION.match(line):
            sections[match.group(1)] = float(match.group(3))  # the average column (Other has no min / max)
        elif match := _COLLISIONS.match(line):
            collisions = float(match.group(1))
    return {"particles": particles, "steps": steps, "loop_s": float(loop.group(1)),
            "ns_wall": {name: 1e9 * seconds / (particles * steps) for name, seconds in sections.items()},
            "collisions_per_particle_step": collisions}


def _process_cpu(pid: int) -> float:
    """User + system CPU seconds of the running process ``pid`` (``/proc/<pid>/stat`` fields 14 and 15)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _git(arguments: list[str]) -> str | None:
    """git's stripped output, None when git is missing or fails."""
    if shutil.which("git") is None:
        return None
    done = subprocess.run(["git", *arguments], capture_output=True, text=True, check=False)
    return done.stdout.strip() if done.returncode == 0 else None


def _tree_files(root: Path) -> list[Path]:
    """The files of a source tree that a build needs (``src/`` without build products, ``bench/``'s inputs)."""
    ignored = shutil.ignore_patterns(*_BUILT_BY_US)
    files = [root / "bench" / name for name in BENCH_FILES]
    for folder, subfolders, names in os.walk(root / "src"):
        subfolders[:] = sorted(set(subfolders) - ignored(folder, subfolders))
        files += [Path(folder) / name for name in set(names) - ignored(folder, names)]
    return sorted(files)


def _tree_digest(root: Path) -> str:
    digest = hashlib.sha256()
    for path in _tree_files(root):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _copy_source(source: SpartaSource, target: Path) -> None:
    """The source's ``src/`` and ``bench/`` into ``target``: copied from a tree, ``git archive`` from a git dir."""
    target.mkdir(parents=True)
    if source.kind == "tree":
        for path in _tree_files(source.path):
            copy = target / path.relative_to(source.path)
            copy.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, copy)
        return
    archive = subprocess.run(["git", f"--git-dir={source.path}", "archive", "--format=tar", source.commit, "src",
                              "bench"], capture_output=True, check=False)
    if archive.returncode != 0:
        raise SpartaUnavailable(f"git archive of {source.path} failed: {archive.stderr.decode()[-200:]}")
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(target, filter="data")
