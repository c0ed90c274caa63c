"""The command line describes itself (issue 15, items 3 and 4): ``--version``, help texts without markup and
with every argument described, and ``foamcouple keys`` from the same schema as the README's table."""

from __future__ import annotations

import argparse
import re
from importlib import metadata

import pytest

from foamcouple import cli
from foamcouple.provenance import git_state
from foamcouple.scene import key_reference, load_scene, reference_markdown

MARKUP = re.compile(r"``|:mod:|:func:|:class:|:data:|\*\*")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_version_prints_the_installed_version_and_the_commit(capsys):
    assert cli.main(["--version"]) == 0
    out = capsys.readouterr().out.strip()
    assert out.startswith(f"foamcouple {metadata.version('foamcouple')}")
    commit, _ = git_state()
    assert (f"(git {commit[:12]}" in out) if commit else out == f"foamcouple {metadata.version('foamcouple')}"


def test_every_verb_and_argument_has_a_help_text_without_markup():
    parser = cli.build_parser()
    texts = [parser.description, parser.epilog]
    verbs = _subparsers(parser)
    assert {"setup", "run", "post", "status", "monitor", "clean", "keys", "study", "validate", "doctor"} <= set(verbs)
    for name, sub in verbs.items():
        texts.append(sub.description)
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"foamcouple {name}: argument {action.dest} has no help text"
            texts.append(action.help)
    for text in texts:
        assert text and not MARKUP.search(text), text


@pytest.mark.parametrize("verb", ["setup", "run", "post", "status", "monitor", "clean", "keys", "study"])
def test_verb_help_renders(verb, capsys):
    assert cli.main([verb, "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: foamcouple {verb}") and not MARKUP.search(out)


def test_keys_lists_every_key_of_the_schema(capsys):
    assert cli.main(["keys"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["key", "default", "valid", "meaning"]
    listed = [line.split()[0] for line in lines[1:]]
    assert listed == [row["key"] for row in key_reference()]


def test_keys_of_a_scene_shows_its_values_and_marks_what_differs(capsys):
    assert cli.main(["keys", "riser", "particles.parcels=1234"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("particles.parcels "))
    assert "1234 *" in row
    default = load_scene("riser").particles.dt
    dt_row = next(line for line in out.splitlines() if line.startswith("particles.dt "))
    assert f"{default!r}" in dt_row


def test_keys_markdown_is_the_readme_table(capsys):
    assert cli.main(["keys", "--markdown"]) == 0
    assert capsys.readouterr().out.strip() == reference_markdown()


def test_keys_with_an_override_in_place_of_the_scene_says_how(capsys):
    assert cli.main(["keys", "particles.parcels=5"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("foamcouple: ") and "foamcouple keys riser particles.parcels=5" in err
