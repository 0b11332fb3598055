# SPDX-License-Identifier: GPL-3.0-or-later
"""The method registry: the paper's three ways to compute the Lambert cosine.

Every feature (bake, compare, live update, command line) takes its methods from
``METHODS``.  A method's kernel computes ``alpha``, the cosine between the normal ``n``
and the light vector ``r``, for one chunk of vertices; the light model
(``lights.py``) supplies ``r`` and the falloff, the same for every method.

A kernel has two steps: ``prepare`` does the per-vertex work that does not depend on
the light, once per chunk; ``cosine`` does the rest, once per light.  Quantities that
depend only on the light live in the light's buffers, which are one element long for
a sun, so a directional light costs a dot product per vertex and little more.

The table methods multiply by reciprocal roots read from the table rather than
divide by roots: the same entries and hash, one rounding apart, and no division.
"""

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .tables import (PAPER_TABLE_SIZES, ROUNDING_MODES, TABLE_SIZE_MAX, TABLE_SIZE_MIN,
                     SqrtTable)
from .vectors import dot3


class ReferenceKernel:
    """Paper eq. 1, exact: ``alpha = (n . r) / (sqrt(n . n) * sqrt(r . r))``.

    Run in float64 it is the ground truth every other method is measured against.
    """

    def __init__(self, dtype=np.float32):
        self.dtype = np.dtype(dtype)
        self.tiny = np.finfo(self.dtype).tiny

    def prepare(self, n, vw):
        length = dot3(n, n, vw.len_n, vw.tmp)
        np.sqrt(length, out=length)

    def cosine(self, n, r, rr, vw, lw, out):
        dot3(n, r, out, vw.tmp)
        length_r = np.sqrt(rr, out=lw.root)
        denominator = np.multiply(vw.len_n, length_r, out=vw.tmp)
        # A zero normal or a light on the vertex has n . r = 0: keep 0 / tiny = 0.
        np.maximum(denominator, self.tiny, out=denominator)
        return np.divide(out, denominator, out=out)


class _TableKernel:
    """A method that reads its roots from a table whose keys start at ``KEY_MIN``."""

    def __init__(self, table_size, rounding='TRUNCATE', dtype=np.float32):
        self.dtype = np.dtype(dtype)
        self.tiny = np.finfo(self.dtype).tiny
        self.table = SqrtTable(table_size, self.KEY_MIN, rounding, self.dtype)


class SqrtTableKernel(_TableKernel):
    """Paper section II.A, eqs. 2-4: normalize both vectors, then both roots from a table.

    ``alpha = (n . r) / (T[f(n . n)] * T[f(r . r)])`` after ``n`` and ``r`` are
    normalized with a real square root (eq. 4), which is what bounds the table's keys.
    The table covers keys [0, 2] (``f(h) = int(h * m)``, index 0 at key 0), so the keys
    of unit vectors, 1 give or take rounding, fall in its middle.
    """

    KEY_MIN = 0.0

    def prepare(self, n, vw):
        length = dot3(n, n, vw.len_n, vw.tmp)
        np.sqrt(length, out=length)
        # Dividing by at least the smallest float keeps a zero vector at zero.
        np.maximum(length, self.tiny, out=length)
        n_unit = np.divide(n, length, out=vw.n_unit)
        key = dot3(n_unit, n_unit, vw.key_n, vw.tmp)
        self.table.inverse_root(key, vw.root_n, vw.index)

    def cosine(self, n, r, rr, vw, lw, out):
        length = np.sqrt(rr, out=lw.root)
        np.maximum(length, self.tiny, out=length)
        r_unit = np.divide(r, length, out=lw.r_scaled)
        key = dot3(r_unit, r_unit, lw.key, lw.tmp)
        inverse_root_r = self.table.inverse_root(key, lw.root, lw.index)
        dot3(vw.n_unit, r_unit, out, vw.tmp)
        out *= vw.root_n
        out *= inverse_root_r
        return out


class IntegratedKernel(_TableKernel):
    """Paper section II.B, eq. 5: normalization folded into the dot product.

    ``k = argmax |r_i|``, ``r' = r / |r_k|`` (so ``r'_k = +-1``), then
    ``alpha = (n . r') / T[f(r' . r')]`` with one table over keys [1, 3].  The normal is
    taken as unit length, so its square root disappears.  (The paper prints the key
    as ``rx' + ry' + rz'``; the sum of squares is what gives the range [1, 3] and what
    its Table I lists.)
    """

    KEY_MIN = 1.0

    def prepare(self, n, vw):
        pass

    def cosine(self, n, r, rr, vw, lw, out):
        magnitude = np.abs(r, out=lw.r_scaled)
        largest = np.maximum(magnitude[0], magnitude[1], out=lw.root)
        np.maximum(largest, magnitude[2], out=largest)
        # A light on the vertex (r = 0) keeps r' = 0, and alpha = 0.
        np.maximum(largest, self.tiny, out=largest)
        r_scaled = np.divide(r, largest, out=lw.r_scaled)
        key = dot3(r_scaled, r_scaled, lw.key, lw.tmp)
        inverse_root = self.table.inverse_root(key, lw.root, lw.index)
        dot3(n, r_scaled, out, vw.tmp)
        out *= inverse_root
        return out


@dataclass(frozen=True)
class Parameter:
    """A method parameter, described once for the operator, the panel and the command line."""
    name: str
    label: str
    description: str
    default: object
    minimum: int = None
    maximum: int = None
    choices: dict = None


TABLE_SIZE = Parameter(
    'table_size', "Table Size",
    "Entries in the square-root table; the paper's m = 10, 100, 1000 give "
    + ", ".join(str(size) for size in PAPER_TABLE_SIZES),
    PAPER_TABLE_SIZES[-1], TABLE_SIZE_MIN, TABLE_SIZE_MAX)
ROUNDING = Parameter(
    'rounding', "Rounding", "How a key that falls between two table entries picks one",
    'TRUNCATE', choices=ROUNDING_MODES)


@dataclass(frozen=True)
class Method:
    identifier: str
    label: str
    description: str
    equation: str
    parameters: tuple
    kernel: Callable

    @property
    def uses_table(self):
        return TABLE_SIZE in self.parameters

    def build(self, table_size=TABLE_SIZE.default, rounding=ROUNDING.default, dtype=np.float32):
        """The method's kernel; a method without a table ignores ``table_size`` and ``rounding``."""
        if self.uses_table:
            return self.kernel(table_size, rounding, dtype)
        return self.kernel(dtype)


METHODS = {method.identifier: method for method in (
    Method('REFERENCE', "Reference",
           "Exact cosine with two square roots per vertex and light (paper eq. 1)",
           "eq. 1", (), ReferenceKernel),
    Method('SQRT_TABLE', "Square-Root Table",
           "Normalize both vectors, then take both square roots from a table "
           "(paper section II.A, eqs. 2-4)",
           "eqs. 2-4", (TABLE_SIZE, ROUNDING), SqrtTableKernel),
    Method('INTEGRATED', "Integrated Normalization",
           "Scale the light vector by its largest component and take one root from a "
           "table over [1, 3]; the normal is taken as unit (paper section II.B, eq. 5)",
           "eq. 5", (TABLE_SIZE, ROUNDING), IntegratedKernel),
)}


@dataclass(frozen=True)
class MethodSpec:
    """One method with its parameters: an entry of a comparison."""
    method: str
    table_size: int = TABLE_SIZE.default
    rounding: str = ROUNDING.default

    @property
    def uses_table(self):
        return get_method(self.method).uses_table

    def _parts(self):
        if not self.uses_table:
            return [self.method]
        return [self.method, str(self.table_size)] + ([] if self.rounding == ROUNDING.default else [self.rounding])

    @property
    def key(self):
        """A name for files and attributes: REFERENCE, INTEGRATED_21, SQRT_TABLE_201_NEAREST."""
        return "_".join(self._parts())

    @property
    def label(self):
        """The same for people: REFERENCE, INTEGRATED 21, SQRT_TABLE 201 NEAREST."""
        return " ".join(self._parts())

    def build(self, dtype=np.float32):
        return get_method(self.method).build(self.table_size, self.rounding, dtype)


def paper_comparison():
    """The paper's set: the reference, then both table methods with 21, 201 and 2001 entries."""
    return [MethodSpec('REFERENCE')] + [MethodSpec(method, size) for method in ('SQRT_TABLE', 'INTEGRATED')
                                        for size in PAPER_TABLE_SIZES]


def get_method(identifier):
    try:
        return METHODS[identifier]
    except KeyError:
        raise ValueError(f"Unknown method {identifier!r}: choose one of {', '.join(METHODS)}") from None


def build_kernel(identifier, table_size=TABLE_SIZE.default, rounding=ROUNDING.default, dtype=np.float32):
    return get_method(identifier).build(table_size, rounding, dtype)


def ground_truth_kernel():
    """``REFERENCE`` in float64: what every method's error is measured against."""
    return ReferenceKernel(np.float64)
