# SPDX-License-Identifier: GPL-3.0-or-later
"""Vector arithmetic on the kernels' (3, N) layout."""

import numpy as np


def dot(a, b, out):
    """Column-wise dot products of (3, n) arrays, either of which may be a (3, 1) column.

    One einsum pass: faster than three products and two sums, and, unlike a BLAS
    matrix-vector product, rounded the same way whatever the array's length.
    """
    if b.shape[1] == 1 and a.shape[1] != 1:
        return np.einsum('ij,i->j', a, b[:, 0], out=out)
    if a.shape[1] == 1 and b.shape[1] != 1:
        return np.einsum('ij,i->j', b, a[:, 0], out=out)
    return np.einsum('ij,ij->j', a, b, out=out)
