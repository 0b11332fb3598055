# SPDX-License-Identifier: GPL-3.0-or-later
"""Adaptive sampling of the world's light: ``samples`` rays per element are a budget.  A
first pass casts an eighth of it at every element, with sample points of their own; the rest
goes where the light is uncertain, judged with the element's neighbours
(its cell of space, facing the same way, at two sizes), since an element that saw no sky in
a few rays may still see some that its neighbours saw.  The light is then each element's
uniform bake at its count: the first pass only chooses the count, so the choice biases
nothing (kept, an element's first rays would leave the open brighter and the dim darker:
6 % in sum on the Sponza's dimmest).  See docs/design.md."""

import numpy as np

from .light_shapes import mix_bits
from .rays import RAY_BATCH

FIRST_SHARE = 8      # the first pass casts the budget over this at every element; counts are its multiples
FIRST_SEED = 1       # the first pass's sample points: independent of the counted rays'
LEAST = 2            # every element gets at least this many times the first pass's rays
MOST = 4             # an element gets at most this many times the budget
# Cells' sizes in frame units (its largest extent is in [0.5, 1)) and most bins (cells that
# share one pool their rays); the larger finds sky a few lit neighbours see: no more dark
# spots than uniform rays leave.
CELLS = ((1.0 / 64.0, 1 << 20), (1.0 / 8.0, 1 << 14))
LEAST_BINS = 1 << 10
PRIOR_RAYS = 16      # the neighbours' estimate weighs as this many of the element's own rays
FITTED = 1 << 18     # elements the budget is fitted on (every k-th beyond): memory stays bounded


def is_adaptive(samples):
    """Whether a budget of ``samples`` rays is spread by a first pass (of two rays or more)."""
    return samples >= 2 * FIRST_SHARE


class Budget:
    """How many rays each element of a source gets: ``observe`` the first pass chunk by
    chunk, ``fit`` once, then ``counts`` chunk by chunk.  Each ray has a value (1 where it
    escapes, for the sky; its light, for an image); an element's uncertainty is their
    deviation, mixed with its neighbours'.  Kept per element: the sums of its first rays'
    values (4 bytes) and, unless the values are 0 or 1, of their squares; cells are found
    again from the positions."""

    def __init__(self, samples, size, squares=False):
        self.samples, self.size = samples, size
        self.first = samples // FIRST_SHARE
        self.most = MOST * samples
        self.sums = np.zeros(size, np.float32)   # of the first rays' values
        self.squares = np.zeros(size, np.float32) if squares else None
        # Per bin: values, squares, rays; about four bins an element, so small sources stay small.
        self._bins = [min(bins, max(LEAST_BINS, 1 << (4 * size).bit_length())) for _, bins in CELLS]
        self._pooled = [np.zeros((3, bins), np.float32) for bins in self._bins]
        self._step = max(1, size // FITTED)   # the budget is fitted on every step-th element
        self._fitted = []
        self._scale = 0.0
        self._least = LEAST * self.first   # rays every element gets: the dim are not starved

    def observe(self, start, stop, positions, normals, columns, sums, squares=None):
        """The sums (d,) of the first rays' values, and of their squares (None: the values are
        0 or 1), of a chunk's distinct elements (3, d each): repeats of an element
        (``columns``) share its rays, so only its first is fitted."""
        squares = sums if squares is None else squares
        self.sums[start:stop] = sums[columns]
        if self.squares is not None:
            self.squares[start:stop] = squares[columns]
        keys = self._keys(positions, normals)
        for pooled, cells in zip(self._pooled, keys):
            for row, values in enumerate((sums, squares)):
                pooled[row] += np.bincount(cells, values, pooled.shape[1])
            pooled[2] += np.bincount(cells, minlength=pooled.shape[1]) * float(self.first)
        chosen = np.arange(-start % self._step, stop - start, self._step)   # every step-th of the source
        if isinstance(columns, slice):
            distinct = chosen
        else:   # the chosen that are their element's first repeat
            distinct = columns[np.intersect1d(chosen, np.unique(columns, return_index=True)[1])]
        self._fitted.append((keys[:, distinct], sums[distinct], squares[distinct]))

    def fit(self):
        """Find the scale that spends the budget, the first pass's rays included: ``samples``
        rays per element that casts (repeats apart) on average."""
        keys, sums, squares = (np.concatenate(part, axis=-1) for part in zip(*self._fitted))
        weights = self._weights(keys, sums, squares)   # float32, as ``counts`` finds them
        target = (self.samples - self.first) * len(weights)
        low, high = 0.0, 1.0
        while self._spent(weights, high) < target and high < 1e12:
            high *= 2.0
        for _ in range(50):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if self._spent(weights, middle) <= target else (low, middle)
        self._scale = low
        # Where even the most rays for every uncertain element leave some over (the rest agree),
        # everyone's least count rises.
        while self._least < self.most and self._spent(weights, low, self._least + self.first) <= target:
            self._least += self.first
        self._fitted = []

    def counts(self, positions, normals, sums, squares=None):
        """Rays (d,) int64 for distinct elements (3, d each) with those first passes' sums (d,)."""
        squares = sums if squares is None else squares
        return self._rays(self._weights(self._keys(positions, normals), sums, squares), self._scale)

    def _keys(self, positions, normals):
        return np.stack([cell_keys(positions, normals, size, bins) for (size, _), bins in zip(CELLS, self._bins)])

    def _weights(self, keys, sums, squares):
        """sigma^(2/3) of each element's estimate: the spread of rays that minimises the summed
        absolute error (sigma the deviation of its rays' values, the largest its neighbours in
        either cell make it)."""
        weight = np.float32(1.0 / (self.first + PRIOR_RAYS))
        variance = np.zeros(np.shape(sums), np.float32)
        for pooled, cells in zip(self._pooled, keys):
            values, squared = pooled[:2, cells] / np.maximum(pooled[2, cells], 1.0)
            mean = (sums + PRIOR_RAYS * values) * weight
            square = (squares + PRIOR_RAYS * squared) * weight
            np.maximum(variance, square - mean * mean, out=variance, casting='unsafe')
        return np.cbrt(variance)

    def _rays(self, weights, scale, least=None):
        wanted = np.floor(scale * weights / self.first) * self.first
        return np.clip(wanted, self._least if least is None else least, self.most).astype(np.int64)

    def _spent(self, weights, scale, least=None):
        return float(self._rays(weights, scale, least).sum())


def cell_keys(positions, normals, size, bins):
    """Each element's cell's bin (d,) uint32 below ``bins`` (a power of two): its position's
    cube of ``size`` and the axis its normal is nearest, with its sign."""
    cube = np.floor(positions / np.float32(size)).astype(np.int64).astype(np.uint32)
    axis = np.argmax(np.abs(normals), axis=0)
    facing = np.take_along_axis(normals, axis[None], axis=0)[0] > 0.0
    side = (2 * axis + facing).astype(np.uint32)
    with np.errstate(over='ignore'):
        key = mix_bits(cube[0] ^ mix_bits(cube[1] ^ mix_bits(cube[2] ^ mix_bits(side + np.uint32(0x9E3779B9)))))
    return key & np.uint32(bins - 1)


def bundles(counts):
    """The elements' rays as lists of ``(count, members)``, elements (indices into
    ``counts``) that get ``count`` rays each; a list holds at most ``RAY_BATCH`` rays (or one
    element's)."""
    bundle, rays = [], 0
    for count in np.unique(counts[counts > 0]):
        members = np.flatnonzero(counts == count)
        while len(members):
            room = max(1, (RAY_BATCH - rays) // int(count))
            bundle.append((int(count), members[:room]))
            rays += int(count) * len(members[:room])
            members = members[room:]
            if rays + count > RAY_BATCH:
                yield bundle
                bundle, rays = [], 0
    if bundle:
        yield bundle
