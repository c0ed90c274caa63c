"""The README documents every scene key as the schema defines it (the keys are an interface)."""

from pathlib import Path

from foamcouple.scene import reference_markdown

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_has_the_current_scene_key_table():
    assert reference_markdown() in README.read_text()


def test_quick_start_is_two_commands():
    text = README.read_text()
    quick = text.split("## Quick start", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    assert [line.split()[0:2] for line in quick.strip().splitlines()] == [["make", "demo"], ["make", "test"]]
