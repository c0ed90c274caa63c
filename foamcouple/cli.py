"""``foamcouple setup | run | post | study | doctor`` — the command line.

Every error a user can cause ends as one line ``foamcouple: <what and how to fix it>`` with exit code 2.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import Scene, builtin_scenes, load_scene, read_case_scene


#: Prefix of the directories ``setup`` stages a new case in and moves an old one aside to (same parent).
STAGING_PREFIX = ".foamcouple-staging-"
ASIDE_PREFIX = ".foamcouple-old-"


def _setup(args: argparse.Namespace) -> None:
    scene = load_scene(args.scene, args.overrides)
    out = Path(args.output)
    _check_output(out, args.force)
    created = _make_parents(out.parent)
    staging = aside = None
    try:
        staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=out.parent))
        os.chmod(staging, atomic.default_dir_mode())  # mkdtemp's 0700 would make the case private
        write_case(scene, staging)
        atomic.write_text(staging / "scene.toml", scene.to_toml())
        if out.is_dir():
            # swap: the old case (or empty directory) goes aside, the new one in, then the old one goes
            aside = Path(tempfile.mkdtemp(prefix=ASIDE_PREFIX, dir=out.parent))
            try:
                os.rename(out, aside)  # onto the empty directory mkdtemp made
            except BaseException:
                os.rmdir(aside)
                aside = None
                raise
            try:
                os.rename(staging, out)
            except BaseException:
                os.rename(aside, out)
                aside = None
                raise
        else:
            os.rename(staging, out)
        staging = None
    except OSError as exc:
        raise FoamcoupleError(f"cannot write the case {_shown(out)}: {exc.strerror or exc}") from None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
            _remove_created(created)
    if aside is not None:
        shutil.rmtree(aside, ignore_errors=True)
    print(f"foamcouple: wrote {scene.scene.kind} case '{scene.scene.name}' to {_shown(out)}")


def _shown(path: str | Path) -> str:
    """A path for a message: one line, printable (control characters and undecodable bytes escaped)."""
    return _one_line(str(path))


def _one_line(text: str) -> str:
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _check_output(out: Path, force: bool) -> None:
    """Refuse an ``-o`` that setup could not write in one piece or must not replace (one-line errors)."""
    shown = _shown(out)
    try:
        name_max = os.pathconf(_existing_ancestor(out.parent), "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if any(len(os.fsencode(part)) > name_max for part in out.parts):
        raise FoamcoupleError(f"-o {shown}: a name is longer than the file system allows ({name_max} bytes)")
    try:
        resolved = out.resolve()
        cwd = Path.cwd().resolve()
        is_link, exists, is_dir = out.is_symlink(), out.exists(), out.is_dir()
        entries = sorted(p.name for p in out.iterdir()) if is_dir and not is_link else []
        is_case = is_dir and (out / "scene.toml").is_file()
    except (OSError, ValueError, RuntimeError) as exc:
        raise FoamcoupleError(f"-o {shown}: cannot use it ({getattr(exc, 'strerror', None) or exc})") from None
    home = Path(os.environ.get("HOME") or "/").resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise FoamcoupleError(f"-o {shown} is the current directory or contains it: choose a new directory")
    if resolved == Path("/") or resolved == home or resolved in home.parents:
        raise FoamcoupleError(f"-o {shown} is / or your home directory (or contains it): choose a new directory")
    if is_link:
        raise FoamcoupleError(f"-o {shown} is a symbolic link (to {_shown(os.readlink(out))}): "
                              "give the directory itself or a new name")
    if exists and not is_dir:
        raise FoamcoupleError(f"-o {shown} exists and is not a directory: choose another -o")
    if entries and not force:
        raise FoamcoupleError(f"{shown} exists and is not empty: choose another -o or add --force")
    if entries and not is_case:
        raise FoamcoupleError(f"{shown} is not empty and not a foamcouple case (no scene.toml): --force replaces "
                              "only a case or an empty directory; choose another -o")


def _existing_ancestor(path: Path) -> Path:
    path = path.absolute()
    while not path.is_dir() and path != path.parent:
        path = path.parent
    return path


def _make_parents(parent: Path) -> list[Path]:
    """Create the missing parents of the case (umask modes); returns them, innermost first."""
    missing = []
    path = parent.absolute()
    try:
        while not path.exists():
            missing.append(path)
            path = path.parent
        if not path.is_dir():
            raise FoamcoupleError(f"cannot write the case: {_shown(path)} is not a directory")
        for directory in reversed(missing):
            directory.mkdir()
    except OSError as exc:
        _remove_created(missing)
        raise FoamcoupleError(f"cannot create {_shown(parent)}: {exc.strerror or exc}") from None
    return missing


def _remove_created(created: list[Path]) -> None:
    for directory in created:  # innermost first; only if still empty
        try:
            directory.rmdir()
        except OSError:
            pass


def write_case(scene: Scene, case_dir: Path) -> None:
    """Write every file the scene needs, and nothing it does not (a box has no OpenFOAM files)."""
    if scene.has_gas:
        from foamcouple.foam.case import write_foam_case

        write_foam_case(scene, case_dir)


NOT_CONVERGED = 3  # exit code of a coupled run that ended without meeting its convergence tests


def _file_error(exc: OSError, case_dir: Path) -> FoamcoupleError:
    """A file of the case that cannot be read or written (a directory where a result file belongs, no
    permission, a full disk) as one line naming it and the way out."""
    where = _shown(exc.filename2 or exc.filename or case_dir)  # os.replace(tmp, target): name the target
    return FoamcoupleError(f"{where}: {exc.strerror or exc}: fix or move it away (or start the run over with "
                           f"'foamcouple run --restart {_shown(case_dir)}')")


def _run(args: argparse.Namespace) -> int:
    try:
        return _run_case(args)
    except OSError as exc:
        raise _file_error(exc, Path(args.case)) from None


def _run_case(args: argparse.Namespace) -> int:
    case_dir = Path(args.case)
    scene = read_case_scene(case_dir)
    if args.np:
        scene = scene.replace(**{"run.np": args.np})
    if args.dry_run:
        print(scene.to_toml(), end="")
        return 0
    if scene.scene.kind == "box":
        from foamcouple.box import run_box

        run_box(scene, case_dir)
    elif scene.has_particles:
        from foamcouple.coupling import run_coupled

        return 0 if run_coupled(scene, case_dir, restart=args.restart)["converged"] else NOT_CONVERGED
    else:
        from foamcouple.foam.runner import run_gas_case

        run_gas_case(scene, case_dir)
    return 0


def _post(args: argparse.Namespace) -> None:
    case_dir = Path(args.case)
    scene = read_case_scene(case_dir)
    from foamcouple.post.report import post_case

    try:
        post_case(scene, case_dir)
    except OSError as exc:
        raise _file_error(exc, case_dir) from None


def _study(args: argparse.Namespace) -> None:
    from foamcouple.post.study import run_study

    run_study(args)


def _libdir(args: argparse.Namespace) -> None:
    from foamcouple.foam.library import library_dir

    print(library_dir())


def _doctor(args: argparse.Namespace) -> None:
    from foamcouple.doctor import doctor

    if not doctor():
        raise FoamcoupleError("some pieces are missing (see above): run 'make test' or the commands listed")


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors as one line, like every other error (exit code 2)."""

    def error(self, message: str):
        print(f"foamcouple: {_one_line(message)} (see '{self.prog} --help')", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="foamcouple", description=__doc__.splitlines()[0])
    verbs = parser.add_subparsers(dest="verb", required=True)

    setup = verbs.add_parser("setup", help="write a case directory for a scene")
    setup.add_argument("scene", help=f"built-in scene ({', '.join(builtin_scenes())}) or a TOML file")
    setup.add_argument("-o", "--output", required=True, help="case directory to write")
    setup.add_argument("--force", action="store_true",
                       help="replace an existing foamcouple case or empty directory (staged, then swapped in)")
    setup.add_argument("overrides", nargs="*", metavar="section.key=value")
    setup.set_defaults(func=_setup)

    run = verbs.add_parser("run", help="run a case (resumes an interrupted run)")
    run.add_argument("case", help="case directory written by 'foamcouple setup'")
    run.add_argument("--np", type=int, default=0, help="MPI ranks for the gas solver")
    run.add_argument("--dry-run", action="store_true", help="print the resolved scene and stop")
    run.add_argument("--restart", action="store_true",
                     help="start a coupled run over: its time directories and state are moved aside, not deleted")
    run.set_defaults(func=_run)

    post = verbs.add_parser("post", help="plots and summary.json of a finished run")
    post.add_argument("case")
    post.set_defaults(func=_post)

    study = verbs.add_parser("study", help="sweep a scene over parcels, time steps and keys")
    study.add_argument("scene")
    study.add_argument("-o", "--output", default=None, help="study directory (default: study-SCENE)")
    study.add_argument("--parcels", default=None, help="comma-separated parcel counts")
    study.add_argument("--dt", default=None, help="comma-separated time steps [s]")
    study.add_argument("--vary", action="append", default=[], metavar="section.key=v1,v2")
    study.add_argument("overrides", nargs="*", metavar="section.key=value")
    study.set_defaults(func=_study)

    doctor = verbs.add_parser("doctor", help="check OpenFOAM, the fvOption library and the Python side")
    doctor.set_defaults(func=_doctor)

    libdir = verbs.add_parser("libdir", help="print the fvOption library's directory (Allrun's LD_LIBRARY_PATH)")
    libdir.set_defaults(func=_libdir)
    return parser


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    """foamcouple's warnings as the user reads them: one line, no source location."""
    return f"foamcouple: warning: {_one_line(str(message))}\n"


def main(argv: list[str] | None = None) -> int:
    warnings.formatwarning = _one_line_warning
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        # argparse cannot take positional overrides after an option (setup SCENE -o DIR key=value ...)
        if extra and hasattr(args, "overrides") and all("=" in item and not item.startswith("-") for item in extra):
            args.overrides = [*args.overrides, *extra]
        elif extra:
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exc:  # argparse's usage errors (exit 2) and --help (exit 0), as a return value
        return exc.code if isinstance(exc.code, int) else 2
    try:
        code = args.func(args)
    except FoamcoupleError as exc:
        print(f"foamcouple: {_one_line(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("foamcouple: interrupted; 'foamcouple run' resumes from the last completed step", file=sys.stderr)
        return 130
    return code or 0


if __name__ == "__main__":
    sys.exit(main())
