"""``foamcouple setup | run | post | study | sensitivity | validate | doctor`` — the command line.

Every error a user can cause ends as one line ``foamcouple: <what and how to fix it>`` with exit code 2.
This module parses the arguments, calls the verbs (:mod:`foamcouple.verbs`, :mod:`foamcouple.post.study`,
:mod:`foamcouple.doctor`) and turns their results and errors into lines and exit codes.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from foamcouple import verbs
from foamcouple.errors import FoamcoupleError, format_warning, one_line
from foamcouple.scene import builtin_scenes, load_scene
from foamcouple.verbs import ASIDE_PREFIX, INTERRUPTED, NOT_CONVERGED, STAGING_PREFIX  # noqa: F401 (the CLI's names)


def _setup(args: argparse.Namespace) -> None:
    verbs.setup(load_scene(args.scene, args.overrides), args.output, force=args.force)


def _run(args: argparse.Namespace) -> int:
    case_dir = Path(args.case)
    if args.dry_run:
        print(verbs.case_scene(case_dir, np=args.np).to_toml(), end="")
        return 0
    return 0 if verbs.run(case_dir, np=args.np, restart=args.restart) else NOT_CONVERGED


def _post(args: argparse.Namespace) -> None:
    verbs.post(args.case)


# study, libdir, bindir and doctor import what they use when called: a command line that does not need PyFoam,
# meshio or Numba does not load them (and doctor can report a missing package instead of failing on it)
def _study(args: argparse.Namespace) -> None:
    from foamcouple.post.study import run_study

    run_study(args)


def _sensitivity(args: argparse.Namespace) -> None:
    from foamcouple.post.sensitivity import run_sensitivity

    run_sensitivity(args)


def _validate(args: argparse.Namespace) -> None:
    from foamcouple.post.validation import validate

    validate(args)


def _names(text: str) -> list[str]:
    return [item.strip() for item in text.split(",") if item.strip()]


def _add_engine(parser: argparse.ArgumentParser) -> None:
    """--workers / --scheduler: where the runs execute (foamcouple.post.executor)."""
    parser.add_argument("--workers", type=int, default=0, metavar="N",
                        help="run the runs on a local Dask cluster of N single-threaded worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the runs on the Dask scheduler at ADDRESS (tcp://HOST:8786), whose workers have "
                             "foamcouple and OpenFOAM and see the output directory (default: in this process)")


def _libdir(args: argparse.Namespace) -> None:
    from foamcouple.foam.library import library_dir

    print(library_dir())


def _bindir(args: argparse.Namespace) -> None:
    from foamcouple.foam.library import solver_dir

    print(solver_dir())


def _doctor(args: argparse.Namespace) -> None:
    from foamcouple.doctor import doctor

    if not doctor():
        raise FoamcoupleError("some pieces are missing (see above): run 'make test' or the commands listed")


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors as one line, like every other error (exit code 2)."""

    def error(self, message: str):
        print(f"foamcouple: {one_line(message)} (see '{self.prog} --help')", file=sys.stderr)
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
    _add_engine(study)
    study.add_argument("overrides", nargs="*", metavar="section.key=value")
    study.set_defaults(func=_study)

    sensitivity = verbs.add_parser("sensitivity", help="Sobol' indices of a scene's results to input ranges, "
                                                       "with bootstrap confidence intervals and the run noise")
    sensitivity.add_argument("scene", help=f"built-in scene ({', '.join(builtin_scenes())}) or a TOML file")
    sensitivity.add_argument("-o", "--output", default=None, help="output directory (default: sensitivity-SCENE)")
    sensitivity.add_argument("--vary", action="append", default=[], metavar="section.key=LOW:HIGH",
                             help="an uncertain input, uniform on LOW to HIGH (repeat for each input)")
    sensitivity.add_argument("--outputs", type=_names, default=None, metavar="NAME,NAME",
                             help="comma-separated summary.json figures (default: the study's figures; "
                                  "collision_rate_measured for a box)")
    sensitivity.add_argument("--samples", type=int, default=64, metavar="N",
                             help="base sample size N, a power of two: N (inputs + 2) runs (default: 64)")
    sensitivity.add_argument("--seed", type=int, default=1, help="seed of the sample and the bootstrap (default: 1)")
    sensitivity.add_argument("--resamples", type=int, default=1000,
                             help="bootstrap resamples of the confidence intervals (default: 1000)")
    sensitivity.add_argument("--confidence", type=float, default=0.95,
                             help="confidence level of the intervals (default: 0.95)")
    _add_engine(sensitivity)
    sensitivity.add_argument("overrides", nargs="*", metavar="section.key=value",
                             help="scene keys of every run (the base the inputs vary from)")
    sensitivity.set_defaults(func=_sensitivity)

    validate = verbs.add_parser("validate", help="run the Tsuji et al. (1984) pipe flows against the paper's data")
    validate.add_argument("-o", "--output", default="validation", help="validation directory (default: validation)")
    validate.add_argument("--loadings", type=_names, default=["tsuji-eta1", "tsuji-eta2", "tsuji-eta4"],
                          help="comma-separated scenes (default: tsuji-eta1,tsuji-eta2,tsuji-eta4)")
    validate.add_argument("--switch-loadings", type=_names, default=["tsuji-eta4"],
                          help="scenes that also run every physics switch (default: tsuji-eta4)")
    validate.add_argument("--switches", type=_names, default=None,
                          help="comma-separated switches to run (default: all; 'none' for none)")
    _add_engine(validate)
    validate.add_argument("overrides", nargs="*", metavar="section.key=value")
    validate.set_defaults(func=_validate)

    doctor = verbs.add_parser("doctor", help="check OpenFOAM, the fvOption library and the Python side")
    doctor.set_defaults(func=_doctor)

    libdir = verbs.add_parser("libdir", help="print the fvOption library's directory (Allrun's LD_LIBRARY_PATH)")
    libdir.set_defaults(func=_libdir)
    bindir = verbs.add_parser("bindir", help="print particleSimpleFoam's directory (Allrun's PATH)")
    bindir.set_defaults(func=_bindir)
    return parser


def main(argv: list[str] | None = None) -> int:
    warnings.formatwarning = format_warning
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
        print(f"foamcouple: {one_line(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"foamcouple: {INTERRUPTED}", file=sys.stderr)
        return 130
    return code or 0


if __name__ == "__main__":
    sys.exit(main())
