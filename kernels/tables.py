# SPDX-License-Identifier: GPL-3.0-or-later
"""Tables of precomputed square roots and their hash function (paper, section II.A).
See docs/design.md."""

import numpy as np

from .errors import InputError

TABLE_SIZE_MIN = 2
TABLE_SIZE_MAX = 1_000_001
PAPER_TABLE_SIZES = (21, 201, 2001)
KEY_SPAN = 2.0

ROUNDING_MODES = {
    'TRUNCATE': "Truncate the scaled key, the paper's f(h) = int(h * m)",
    'NEAREST': "Round the scaled key to the nearest entry: half the error for the same size",
}


def validate_table_size(size):
    """Raise ValueError unless ``size`` is an integer table size the methods accept."""
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)):
        raise InputError("Table size must be an integer, not {size!r}", size=size)
    if not TABLE_SIZE_MIN <= size <= TABLE_SIZE_MAX:
        raise InputError("Table size {size} is out of range: it must be from {low:,} to {high:,}", size=size,
                         low=TABLE_SIZE_MIN, high=TABLE_SIZE_MAX)


def validate_rounding(rounding):
    if rounding not in ROUNDING_MODES:
        raise InputError("Rounding must be one of {choices}, not {rounding!r}", choices=', '.join(ROUNDING_MODES),
                         rounding=rounding)


class SqrtTable:
    """Square roots of the keys ``key_min + i / m`` for ``i = 0 .. size - 1`` (the paper's Table I).

    ``index = int(key * m - offset)`` is the hash of eq. 3 shifted so that index 0 is
    ``key_min``; round-to-nearest is the same expression with half an entry folded
    into ``offset``.  Indices are clipped to the table so that a degenerate key (a
    zero vector, NaN) reads a valid entry instead of memory outside it.

    The kernels read ``inverse_roots``, the reciprocals of the same entries, so that
    the paper's division by a root becomes a multiplication; the root 0 (key 0, met
    only by a zero vector) gets the reciprocal 0, which makes its cosine 0 instead
    of a division by zero.
    """

    def __init__(self, size, key_min, rounding='TRUNCATE', dtype=np.float32):
        validate_table_size(size)
        validate_rounding(rounding)
        self.size = int(size)
        self.key_min = float(key_min)
        self.rounding = rounding
        self.m = (self.size - 1) / KEY_SPAN
        self.offset = self.key_min * self.m - (0.5 if rounding == 'NEAREST' else 0.0)
        self.keys = self.key_min + np.arange(self.size, dtype=np.float64) / self.m
        scalar = np.dtype(dtype).type
        roots = np.sqrt(self.keys)
        self.roots = roots.astype(scalar)
        self.inverse_roots = np.divide(1.0, roots, out=np.zeros_like(roots), where=roots > 0.0).astype(scalar)
        self._m = scalar(self.m)
        self._offset = scalar(self.offset)

    def inverse_root(self, key, out, index):
        """``out = 1 / roots[f(key)]``; ``out`` and ``index`` (intp) are buffers shaped like ``key``."""
        np.multiply(key, self._m, out=out)
        np.subtract(out, self._offset, out=out)
        # A C cast truncates toward zero: this is the paper's int().
        np.copyto(index, out, casting='unsafe')
        # mode='clip' clamps the index into the table, and skips the bounds check too.
        np.take(self.inverse_roots, index, out=out, mode='clip')
        return out
