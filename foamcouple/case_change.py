"""``foamcouple run CASE key=value ...``: change a set-up case's scene in place, the way ``setup`` would have
written it, or say why it cannot be.

The overrides are validated as setup's are. Each file setup writes is written for the old and the new scene
(in scratch directories); the files whose text differs are the change's. Each is rewritten (atomic) when the
case still holds setup's text of it; one that was edited since (by the user, or by a run: a moved ``endTime``)
or a changed mesh (``system/blockMeshDict``) makes the change a one-line error naming the way out — setting the
case up again, ``foamcouple setup CASE/scene.toml -o CASE --force key=value``. Then ``scene.toml`` and the
manifest are written. Whether the run resumes is the checkpoint's call: a change of any key outside
:data:`foamcouple.resume.RESUME_FREE_KEYS` no longer fits it, and the run starts over (its results moved aside,
as ``--restart`` does), saying so.
"""

from __future__ import annotations

from pathlib import Path

from foamcouple import atomic
from foamcouple.case import SCENE_FILE, Case
from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.manifest import read_manifest, setup_texts, write_manifest
from foamcouple.resume import scene_fingerprint
from foamcouple.scene import Scene

MESH_DICTIONARY = "system/blockMeshDict"


def change_case(case: Case, overrides: tuple[str, ...], say=print) -> tuple[Scene, bool]:
    """Apply ``overrides`` to the case (module docstring); returns (the new scene, whether the run must start
    over because its checkpoint no longer fits). The caller holds the case lock."""
    old = case.scene
    new = case.scene_with(overrides)
    if new.to_dict() == old.to_dict():
        return new, False
    shown, keys = one_line(str(case)), one_line(" ".join(overrides))
    again = f"set the case up again: 'foamcouple setup {shown}/{SCENE_FILE} -o {shown} --force {keys}'"
    before, after = setup_texts(old), setup_texts(new)
    changed = sorted(name for name in {*before, *after} if before.get(name) != after.get(name))
    if MESH_DICTIONARY in changed:
        raise FoamcoupleError(f"{keys}: changes the mesh ({MESH_DICTIONARY}), which a run cannot take over: {again}")
    edited = [name for name in changed if _current(case.path(name)) != before.get(name)]
    if edited:
        raise FoamcoupleError(f"{keys}: changes {', '.join(edited)}, which differ from what setup wrote (edited since, "
                              f"or moved on by a run): {again}")
    for name in changed:
        if name in after:
            case.path(name).parent.mkdir(parents=True, exist_ok=True)
            atomic.write_bytes(case.path(name), after[name])
        else:
            case.path(name).unlink(missing_ok=True)
    atomic.write_text(case.scene_file, new.to_toml())
    listed = read_manifest(case)
    if listed is not None:
        write_manifest(case, (listed - set(before)) | set(after))
    restart = case.checkpoint_file.is_file() and scene_fingerprint(new) != scene_fingerprint(old)
    say(f"foamcouple: {shown}: {keys} recorded in {SCENE_FILE}"
        + (f" (rewrote {', '.join(changed)})" if changed else "")
        + ("; the checkpoint no longer fits the scene, so the run starts over (its results are moved aside)"
           if restart else ""))
    return new, restart


def _current(path: Path) -> bytes | None:
    try:
        return path.read_bytes()
    except OSError:
        return None
