"""borrowed(): the same array without a memory-info block, for the kernels' inner calls."""

import sys

import numpy as np

from foamcouple.backends.numba.borrow import borrowed
from foamcouple.backends.numba.conf import kernel


@kernel
def _scale_rows(view, factor):
    for i in range(view.shape[0]):
        for j in range(view.shape[1]):
            view[i, j] *= factor


@kernel
def _through_borrowed_views(table, factor, calls):
    """Pass a borrowed view of a 2-D array to a non-inlined function ``calls`` times; return the view's shape,
    strides and sum (read back through the view)."""
    view = borrowed(table)
    for _ in range(calls):
        _scale_rows(view, factor)
    return view.shape[0], view.shape[1], view.strides[0], view.strides[1], view.sum()


def test_a_borrowed_view_reads_and_writes_the_arrays_memory_and_leaves_its_reference_count():
    # Arrange: a non-contiguous source would be a bug of the caller; the kernels borrow C-contiguous arrays
    table = np.arange(12.0).reshape(4, 3)
    before = sys.getrefcount(table)
    # Act
    rows, columns, row_stride, column_stride, total = _through_borrowed_views(table, 2.0, 3)
    # Assert: the writes landed in the caller's array, the view has its shape and strides, and neither the calls
    # nor the view's end changed the array's reference count (a view without a memory-info block counts nothing)
    assert (rows, columns, row_stride, column_stride) == (4, 3, 24, 8)
    assert np.array_equal(table, 8.0 * np.arange(12.0).reshape(4, 3))
    assert total == 8.0 * 66.0
    assert sys.getrefcount(table) == before
