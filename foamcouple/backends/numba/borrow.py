"""Borrowed array views for the kernels' inner calls.

Numba counts references to an array with an atomic increment and decrement of its memory-info block each time
the array is bound to a new variable: at every call of a non-inlined function it is passed to, and at every
inlined call where it stays live across a branch. In a per-cell or per-piece loop these locked instructions
cost more than the arithmetic (measured: 48 per cell in the collide stage, ~30 per piece in the move). A
*borrowed* view has the same data, shape and strides and no memory-info block (like an array made by
``numba.carray``), so its reference counts are a test of a null pointer. A kernel borrows its arguments once,
at its top: the caller's arrays keep the memory alive for the whole call, and nothing borrowed escapes it.

The test is still a call (``NRT_incref`` and ``NRT_decref`` are never inlined), and a call makes the caller
spill its live vector registers: the per-candidate and per-cell paths therefore pass no array into an inlined
function at all (``collide._test``, ``collide._collide_range``; −22 % of the ``babovsky_pairs`` collide stage,
bench/RESULTS.md).
"""

from numba.core import cgutils, types
from numba.extending import intrinsic


@intrinsic
def borrowed(typingctx, array):
    """The array as a view without a memory-info block (module docstring)."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, signature, args):
        source = context.make_array(array)(context, builder, value=args[0])
        view = context.make_array(array)(context, builder)
        for field in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(view, field, getattr(source, field))
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return array(array), codegen
