# SPDX-License-Identifier: GPL-3.0-or-later
"""Vector arithmetic on the kernels' (3, N) layout."""

import numpy as np


def dot3(a, b, out, tmp):
    """``out = a . b`` for (3, n) arrays, either of which may be a (3, 1) column."""
    np.multiply(a[0], b[0], out=out)
    np.multiply(a[1], b[1], out=tmp)
    out += tmp
    np.multiply(a[2], b[2], out=tmp)
    out += tmp
    return out
