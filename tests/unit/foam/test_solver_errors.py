"""OpenFOAM's failures as one readable line (issue 15, item 5) and the gas solve's way to residualControl (the
progress bar's completion), on log text as OpenFOAM 1912 writes it."""

from __future__ import annotations

import math

import pytest

from foamcouple.foam.solver_log import (MESSAGE_LIMIT, SolverLogAnalyzer, controlled_fields, convergence_fraction,
                                        fatal_error, shorten)
from tests.unit.foam.test_pyfoam import LOG

# simpleFoam without 0/U, run with FOAM_ABORT=1: the message, its location, then the stack trace
MISSING_FIELD = """\
Reading field U



--> FOAM FATAL ERROR: 
cannot find file "/cases/riser/0/U"

    From function virtual Foam::autoPtr<Foam::ISstream> Foam::fileOperations::uncollatedFileOperation::readStream(Foam::regIOobject&, const Foam::fileName&, const Foam::word&, bool) const
    in file global/fileOperations/uncollatedFileOperation/uncollatedFileOperation.C at line 548.

FOAM aborting (FOAM_ABORT set)

#0  Foam::error::printStack(Foam::Ostream&) at ??:?
#1  Foam::error::abort() at ??:?
#2  Foam::regIOobject::readStream(bool) at ??:?
"""

# a misspelt divScheme, decomposed on two ranks (mpirun prefixes every line with its rank)
BROKEN_ENTRY = """\
Time = 1

[1] 
[1] 
[1] --> FOAM FATAL IO ERROR: 
[1] Entry 'div(phi,U)' not found in dictionary "/cases/riser/system/fvSchemes.divSchemes"
[1] 
[1] 
[1] file: /cases/riser/system/fvSchemes.divSchemes from line 26 to line 30.
[1] 
[1]     From function const Foam::entry& Foam::dictionary::lookupEntry(const Foam::word&, Foam::keyType::option) const
[1]     in file db/dictionary/dictionary.C at line 408.
[1] 
FOAM parallel run exiting
"""


def test_a_fatal_error_is_its_message_and_location_without_the_stack():
    assert fatal_error(MISSING_FIELD.splitlines(), "/cases/riser") == (
        'cannot find file "0/U" (uncollatedFileOperation.C:548)')


def test_a_fatal_io_error_of_a_parallel_run_names_the_entry_and_the_file():
    message = fatal_error(BROKEN_ENTRY.splitlines(keepends=True), "/cases/riser")
    assert message == ("Entry 'div(phi,U)' not found in dictionary \"system/fvSchemes.divSchemes\"; "
                       "file: system/fvSchemes.divSchemes from line 26 to line 30. (dictionary.C:408)")


def test_a_log_without_a_fatal_block_has_none():
    assert fatal_error(LOG.splitlines()) is None


def test_a_long_message_is_cut_at_a_word_boundary():
    words = " ".join(f"word{i}" for i in range(200))
    message = fatal_error(["--> FOAM FATAL ERROR: ", words, "    From function f()", "    in file a/b.C at line 7."])
    text, location = message.rsplit(" (", 1)
    assert location == "b.C:7)" and text.endswith(" …") and len(text) <= MESSAGE_LIMIT + 2
    assert words.startswith(text.removesuffix(" …")) and words[len(text) - 2] == " "  # a whole word last
    assert shorten("short enough") == "short enough"


@pytest.mark.parametrize("first, latest, expected", [
    (1.0, 1e-2, 0.5),  # two of four decades to 1e-4
    (1.0, 1.0, 0.0),
    (1.0, 2.0, 0.0),  # residuals grew: no progress, not negative
    (1.0, 1e-5, 1.0),  # past the tolerance
    (1e-5, 1e-5, 1.0),  # started below it
    (1.0, math.nan, 0.0),
])  # fmt: skip
def test_the_convergence_fraction_counts_decades_to_the_tolerance(first, latest, expected):
    assert convergence_fraction(first, latest, 1e-4) == pytest.approx(expected)


def test_the_solve_is_as_far_as_its_slowest_controlled_field():
    log = SolverLogAnalyzer()
    for line in LOG.splitlines(keepends=True):
        log.analyzeLine(line)
    log.close()
    # p: 0.5 -> 0.05, one of log10(0.5/1e-4) = 3.7 decades; Ux (1 -> 0.1) is not controlled
    assert log.convergence(controlled_fields("kEpsilon"), 1e-4) == pytest.approx(1 / math.log10(5e3))
    assert controlled_fields("laminar") == ("p",)
