"""``foamcouple setup | run | post | study | doctor`` — the command line.

Every error a user can cause ends as one line ``foamcouple: <what and how to fix it>`` with exit code 2.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.scene import Scene, builtin_scenes, load_scene, read_case_scene


def _setup(args: argparse.Namespace) -> None:
    scene = load_scene(args.scene, args.overrides)
    out = Path(args.output)
    if out.exists() and any(out.iterdir()) and not args.force:
        raise FoamcoupleError(f"{out} exists and is not empty: choose another -o or add --force")
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        write_case(scene, staging)
        atomic.write_text(staging / "scene.toml", scene.to_toml())
        if out.exists():
            shutil.rmtree(out)
        staging.rename(out)
    finally:
        if staging.exists():
            shutil.rmtree(staging)
    print(f"foamcouple: wrote {scene.scene.kind} case '{scene.scene.name}' to {out}")


def write_case(scene: Scene, case_dir: Path) -> None:
    """Write every file the scene needs, and nothing it does not (a box has no OpenFOAM files)."""
    if scene.has_gas:
        from foamcouple.foam.case import write_foam_case

        write_foam_case(scene, case_dir)


def _run(args: argparse.Namespace) -> None:
    case_dir = Path(args.case)
    scene = read_case_scene(case_dir)
    if args.np:
        scene = scene.replace(**{"run.np": args.np})
    if args.dry_run:
        print(scene.to_toml(), end="")
        return
    if scene.scene.kind == "box":
        from foamcouple.box import run_box

        run_box(scene, case_dir)
    elif scene.has_particles:
        from foamcouple.coupling import run_coupled

        run_coupled(scene, case_dir)
    else:
        from foamcouple.foam.runner import run_gas_case

        run_gas_case(scene, case_dir)


def _post(args: argparse.Namespace) -> None:
    case_dir = Path(args.case)
    scene = read_case_scene(case_dir)
    from foamcouple.post.report import post_case

    post_case(scene, case_dir)


def _study(args: argparse.Namespace) -> None:
    from foamcouple.post.study import run_study

    run_study(args)


def _doctor(args: argparse.Namespace) -> None:
    from foamcouple.doctor import doctor

    if not doctor():
        raise FoamcoupleError("some pieces are missing (see above): run 'make test' or the commands listed")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="foamcouple", description=__doc__.splitlines()[0])
    verbs = parser.add_subparsers(dest="verb", required=True)

    setup = verbs.add_parser("setup", help="write a case directory for a scene")
    setup.add_argument("scene", help=f"built-in scene ({', '.join(builtin_scenes())}) or a TOML file")
    setup.add_argument("-o", "--output", required=True, help="case directory to write")
    setup.add_argument("--force", action="store_true", help="replace an existing directory")
    setup.add_argument("overrides", nargs="*", metavar="section.key=value")
    setup.set_defaults(func=_setup)

    run = verbs.add_parser("run", help="run a case (resumes an interrupted run)")
    run.add_argument("case", help="case directory written by 'foamcouple setup'")
    run.add_argument("--np", type=int, default=0, help="MPI ranks for the gas solver")
    run.add_argument("--dry-run", action="store_true", help="print the resolved scene and stop")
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
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    # argparse cannot take positional overrides after an option (setup SCENE -o DIR key=value ...)
    if extra and hasattr(args, "overrides") and all("=" in item and not item.startswith("-") for item in extra):
        args.overrides = [*args.overrides, *extra]
    elif extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        args.func(args)
    except FoamcoupleError as exc:
        print(f"foamcouple: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("foamcouple: interrupted; 'foamcouple run' resumes from the last completed step", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
