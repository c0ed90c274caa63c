"""Every input failure is one line (issue 11): scene files that are not UTF-8 or start with a BOM, and
sizes the kernels or the machine cannot take, fail in ``setup`` (exit 2, one line, nothing written), and
fail before anything is allocated (``geometry.cells_radial=10**12`` once built a 7 TiB grid).
"""

from __future__ import annotations

from unittest import mock

import pytest

from foamcouple.cli import main
from foamcouple.errors import FoamcoupleError
from foamcouple.mesh import graded_faces
from foamcouple.scene import MAX_CELLS, MAX_PARCELS, load_scene


def _setup_fails(tmp_path, capsys, scene, *overrides, words=()):
    out = tmp_path / "case"
    code = main(["setup", str(scene), "-o", str(out), *overrides])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("foamcouple: "), err
    assert all(w in lines[0] for w in words), lines[0]
    assert not out.exists()
    return lines[0]


@pytest.mark.parametrize(
    "content, words",
    [
        (b'[scene]\nname = "caf\xe9"\n', ("not UTF-8", "0xe9")),
        (b'\xef\xbb\xbf[scene]\nkind = "box"\n', ("byte-order mark",)),
        ('[scene]\nkind = "box"\n'.encode("utf-16"), ("not UTF-8",)),
        (b"[scene\n", ("not valid TOML",)),
        (b"[run]\nseed = " + b"9" * 5000 + b"\n", ("not valid TOML",)),
        (b"v = " + b"[" * 3000 + b"]" * 3000 + b"\n", ("not valid TOML",)),
    ],
    ids=["latin1", "bom", "utf16", "syntax", "5000-digit-int", "deep-nesting"],
)
def test_bad_scene_files_are_one_line(tmp_path, capsys, content, words):
    path = tmp_path / "scene.toml"
    path.write_bytes(content)
    _setup_fails(tmp_path, capsys, path, words=(str(path), *words))


@pytest.mark.parametrize(
    "override, words",
    [
        ("geometry.cells_radial=1000000000000", ("geometry.cells_radial", f"at most {MAX_CELLS}")),
        ("geometry.cells_axial=10000000", ("geometry.cells_axial", f"at most {MAX_CELLS}")),
        ("run.seed=100000000000000000000000", ("run.seed", "2**63")),
        (f"run.seed={2**63}", ("run.seed", "2**63")),
        ("particles.parcels=1000000000000", ("particles.parcels", "1e+08")),
        (f"particles.parcels={MAX_PARCELS + 1}", ("particles.parcels",)),
        ("particles.parcels=1e12", ("particles.parcels", "expected int")),
        ("coupling.max_iterations=" + "9" * 5000, ("coupling.max_iterations", "expected int")),
        ("run.threads=100000", ("run.threads",)),
        ("gas.velocity=1e200", ("gas.velocity", "non-finite")),
        ("gas.tolerance=nan", ("gas.tolerance", "finite")),
    ],
)
def test_sizes_are_bounded_in_setup(tmp_path, capsys, override, words):
    """Checked before a grid beyond MAX_CELLS is built (the riser with particles builds its radial grid in the
    scene's check; not timed since issue 32: a busy machine may take any time)."""
    def small_grid(length, n, expansion_ratio):
        assert n <= MAX_CELLS, f"a grid of {n} cells was built"
        return graded_faces(length, n, expansion_ratio)

    with mock.patch("foamcouple.mesh.graded_faces", side_effect=small_grid):
        _setup_fails(tmp_path, capsys, "riser", override, words=words)


def test_box_cells_are_bounded():
    with pytest.raises(FoamcoupleError, match="box.cells = 1000 gives 1000000000 cells"):
        load_scene("box", ["box.cells=1000"])


def test_bounds_admit_the_largest_valid_values():
    scene = load_scene("riser", ["coupling.mode=off", f"run.seed={2**63 - 1}", f"particles.parcels={MAX_PARCELS}",
                                 "geometry.cells_radial=100", "geometry.cells_axial=10000"])
    assert scene.run.seed == 2**63 - 1 and scene.geometry.cells_radial * scene.geometry.cells_axial == MAX_CELLS


def test_usage_errors_are_one_line(capsys):
    assert main(["setup", "box"]) == 2  # no -o
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("foamcouple: ") and "--help" in lines[0]


def test_control_characters_in_messages_stay_on_one_line(tmp_path, capsys):
    _setup_fails(tmp_path, capsys, "box", "gas.a\nb=1", words=("gas.a\\nb",))
