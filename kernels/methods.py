# SPDX-License-Identifier: GPL-3.0-or-later
"""The method registry (``METHODS``): the paper's three ways to compute the Lambert cosine, and
one more, each with its kernel.  See docs/design.md."""

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import InputError
from .tables import (PAPER_TABLE_SIZES, ROUNDING_MODES, TABLE_SIZE_MAX, TABLE_SIZE_MIN,
                     SqrtTable)
from .vectors import dot


def _clamped(out, falloff, vw):
    """Divide by the falloff when there is one, then drop negative cosines."""
    if falloff is not None:
        np.divide(out, falloff, out=out)
    return np.maximum(out, vw.constant(0.0), out=out)


def _smallest_length(dtype):
    """The square root of the smallest normal float: a length that, times another at least as
    long, is still a normal float.  Added to a unit length it changes nothing."""
    return np.dtype(dtype).type(np.sqrt(np.finfo(dtype).tiny))


class ReferenceKernel:
    """Paper eq. 1, exact: ``alpha = (n . r) / (sqrt(n . n) * sqrt(r . r))``.

    Run in float64 it is the ground truth every other method is measured against.
    ``sqrt(r . r)`` is taken of the clamped square the falloff uses, so that a light on
    the vertex divides 0 by a positive number.
    """

    def __init__(self, dtype=np.float32):
        self.dtype = np.dtype(dtype)
        self.smallest = _smallest_length(self.dtype)

    def prepare(self, n, vw):
        length = dot(n, n, vw.len_n)
        np.sqrt(length, out=length)
        # A zero normal divides 0 by a length whose product with sqrt(falloff) is no zero.
        np.add(length, self.smallest, out=length)

    def lambert(self, n, r, rr, falloff, vw, lw, out):
        if falloff is None:
            # A sun's |r| is one number: divide the vector by it, not every vertex.
            dot(n, np.divide(r, np.sqrt(rr, out=lw.root), out=lw.r_scaled), out)
            np.divide(out, vw.len_n, out=out)
        else:
            dot(n, r, out)
            denominator = np.sqrt(falloff, out=vw.tmp)
            np.multiply(denominator, vw.len_n, out=denominator)
            np.divide(out, denominator, out=out)
        return _clamped(out, falloff, vw)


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
        length = dot(n, n, vw.len_n)
        np.sqrt(length, out=length)
        np.add(length, self.tiny, out=length)  # keeps a zero vector at zero
        n_unit = np.divide(n, length, out=vw.n_unit)
        key = dot(n_unit, n_unit, vw.key_n)
        self.table.inverse_root(key, vw.root_n, vw.index)

    def lambert(self, n, r, rr, falloff, vw, lw, out):
        length = np.sqrt(rr if falloff is None else falloff, out=lw.root)
        r_unit = np.divide(r, length, out=lw.r_scaled)
        key = dot(r_unit, r_unit, lw.key)
        inverse_root_r = self.table.inverse_root(key, lw.root, lw.index)
        dot(vw.n_unit, r_unit, out)
        np.multiply(out, vw.root_n, out=out)
        np.multiply(out, inverse_root_r, out=out)
        return _clamped(out, falloff, vw)


class IntegratedKernel(_TableKernel):
    """Paper section II.B, eq. 5: normalization folded into the dot product.

    ``k = argmax |r_i|``, ``r' = r / |r_k|`` (so ``r'_k = +-1``), then
    ``alpha = (n . r') / T[f(r' . r')]`` with one table over keys [1, 3].  The normal is
    taken as unit length, so its square root disappears.  (The paper prints the key
    as ``rx' + ry' + rz'``; the sum of squares is what gives the range [1, 3] and what
    its Table I lists.)  ``r'`` is never made: with ``a = 1 / |r_k|``, the key is
    ``a^2 (r . r)`` (the light model computes ``r . r`` anyway) and ``n . r' = a (n . r)``.
    """

    KEY_MIN = 1.0

    def __init__(self, table_size, rounding='TRUNCATE', dtype=np.float32):
        super().__init__(table_size, rounding, dtype)
        # A smaller largest component means r . r below the smallest normal float, which the
        # light model refuses or has on the light; the floor keeps a^2 finite there.
        self.smallest_component = self.dtype.type(np.sqrt(np.finfo(self.dtype).tiny / 3.0))

    def prepare(self, n, vw):
        pass

    def lambert(self, n, r, rr, falloff, vw, lw, out):
        magnitude = np.abs(r, out=lw.r_scaled)
        largest = np.maximum(magnitude[0], magnitude[1], out=lw.root)
        np.maximum(largest, magnitude[2], out=largest)
        np.maximum(largest, lw.constant(self.smallest_component), out=largest)
        scale = np.divide(1.0, largest, out=largest)
        key = np.multiply(scale, scale, out=lw.key)
        np.multiply(key, rr, out=key)
        inverse_root = self.table.inverse_root(key, lw.tmp, lw.index)
        dot(n, r, out)
        np.multiply(out, scale, out=out)
        np.multiply(out, inverse_root, out=out)
        return _clamped(out, falloff, vw)


def fast_inverse_sqrt(x, out, scratch):
    """``out`` = 1 / sqrt(``x``) for float32, from the bits: a first guess then one Newton step.

    Viewing a float's bits as an integer gives roughly a scaled, shifted log2 of it;
    ``MAGIC - (bits >> 1)`` is then roughly the bits of ``x ** -0.5``.  One Newton step
    ``y (3 - x y^2) / 2`` squares the guess's relative error (its bound is derived in
    the tests).  0 gives a large finite number, not infinity.
    """
    bits = out.view(np.int32)
    np.right_shift(x.view(np.int32), 1, out=bits)
    np.subtract(FastRsqrtKernel.MAGIC, bits, out=bits)
    np.multiply(out, out, out=scratch)
    np.multiply(scratch, x, out=scratch)
    np.multiply(scratch, -0.5, out=scratch)
    np.add(scratch, 1.5, out=scratch)
    np.multiply(out, scratch, out=out)
    return out


class FastRsqrtKernel:
    """Beyond the paper: eq. 1 with both reciprocal square roots from the float bit trick
    (the "fast inverse square root") and one Newton step; float32 only."""

    MAGIC = np.int32(0x5F375A86)  # Lomont's constant: a smaller worst case than Quake's 0x5F3759DF

    def __init__(self, dtype=np.float32):
        if np.dtype(dtype) != np.float32:
            raise ValueError("FAST_RSQRT works on float32 bits only")
        self.dtype = np.dtype(np.float32)

    def prepare(self, n, vw):
        fast_inverse_sqrt(dot(n, n, vw.len_n), vw.root_n, vw.tmp)

    def lambert(self, n, r, rr, falloff, vw, lw, out):
        inverse_length_r = fast_inverse_sqrt(rr if falloff is None else falloff, lw.root, lw.tmp)
        dot(n, r, out)
        np.multiply(out, vw.root_n, out=out)
        np.multiply(out, inverse_length_r, out=out)
        return _clamped(out, falloff, vw)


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
    Method('FAST_RSQRT', "Fast Inverse Square Root",
           "Eq. 1 with both reciprocal square roots from the float bit trick and one "
           "Newton step (beyond the paper; relative error under 0.4 %)",
           "eq. 1, bit-level rsqrt", (), FastRsqrtKernel),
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


def parse_method_specs(text):
    """MethodSpecs from a spec such as ``REFERENCE,INTEGRATED:21,SQRT_TABLE:201:NEAREST``.

    Each entry is ``METHOD[:TABLE_SIZE[:ROUNDING]]``; a method with a table and no size
    gets the default size.  Raises ValueError naming the entry at fault.
    """
    specs = []
    for entry in (part.strip() for part in text.split(',')):
        fields = entry.split(':')
        if not entry or len(fields) > 3:
            raise InputError("Bad method spec {entry!r}: write METHOD[:TABLE_SIZE[:ROUNDING]]", entry=entry)
        method = get_method(fields[0].upper())
        if len(fields) > 1 and not method.uses_table:
            raise InputError("Bad method spec {entry!r}: {method} has no table", entry=entry, method=method.identifier)
        try:
            size = int(fields[1]) if len(fields) > 1 else TABLE_SIZE.default
        except ValueError:
            raise InputError("Bad method spec {entry!r}: the table size must be an integer", entry=entry) from None
        spec = MethodSpec(method.identifier, size, fields[2].upper() if len(fields) > 2 else ROUNDING.default)
        spec.build()  # the size and rounding are checked here
        specs.append(spec)
    return specs


def paper_comparison():
    """The paper's set: the reference, then both table methods with 21, 201 and 2001 entries."""
    return [MethodSpec('REFERENCE')] + [MethodSpec(method, size) for method in ('SQRT_TABLE', 'INTEGRATED')
                                        for size in PAPER_TABLE_SIZES]


def benchmark_comparison():
    """The paper's set and FAST_RSQRT, the table-free root a float32 kernel can also take."""
    return paper_comparison() + [MethodSpec('FAST_RSQRT')]


def get_method(identifier):
    try:
        return METHODS[identifier]
    except KeyError:
        raise InputError("Unknown method {method!r}: choose one of {choices}", method=identifier,
                         choices=', '.join(METHODS)) from None


def build_kernel(identifier, table_size=TABLE_SIZE.default, rounding=ROUNDING.default, dtype=np.float32):
    return get_method(identifier).build(table_size, rounding, dtype)


def ground_truth_kernel():
    """``REFERENCE`` in float64: what every method's error is measured against."""
    return ReferenceKernel(np.float64)
