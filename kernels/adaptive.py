# SPDX-License-Identifier: GPL-3.0-or-later
"""Adaptive sampling of the sky and ambient occlusion: ``samples`` rays per element are a
budget.  A first pass casts a quarter of it at every element; the rest goes where the
estimate is uncertain, judged with the element's neighbours (its cell of space, facing the
same way, at two sizes), since an element that saw no sky in a few rays may still see some
that its neighbours saw.  An element's later rays continue its first ones' sequence, so an element
given n rays has exactly the light a uniform bake of n rays gives it.  See docs/design.md."""

import numpy as np

from .light_shapes import mix_bits
from .rays import RAY_BATCH

FIRST_SHARE = 4      # the first pass casts the budget over this at every element
MOST = 4             # an element gets at most this many times the budget
# Cells' sizes in frame units (its largest extent is in [0.5, 1)) and bins (cells that share
# one pool their rays); the larger finds sky a few lit neighbours see: no more dark spots than
# uniform rays leave.
CELLS = ((1.0 / 64.0, 1 << 20), (1.0 / 8.0, 1 << 14))
PRIOR_RAYS = 16      # the neighbours' estimate weighs as this many of the element's own rays
FITTED = 1 << 20     # elements the budget is fitted on (every k-th beyond): memory stays bounded


def is_adaptive(samples):
    """Whether a budget of ``samples`` rays is split into two passes."""
    return samples >= 2 * FIRST_SHARE


class Budget:
    """How many rays each element of a source gets: ``observe`` the first pass chunk by
    chunk, ``fit`` once, then ``counts`` chunk by chunk.  Kept per element: the first
    pass's escaping rays (4 bytes); neighbours' cells are found again from the positions."""

    def __init__(self, samples, size, again=False):
        self.samples, self.size = samples, size
        self.again = again   # an element given more rays casts its first ones again
        self.first = samples // FIRST_SHARE
        self.most = MOST * samples
        self.escaped = np.zeros(size, np.float32)   # the first pass's escaping rays per element
        self._pooled = [(np.zeros(bins), np.zeros(bins)) for _, bins in CELLS]   # escaping rays, rays
        self._step = max(1, size // FITTED)   # the budget is fitted on every step-th element
        self._fitted = []
        self._scale = 0.0

    def observe(self, start, stop, positions, normals, columns, escaped):
        """The first pass's escaping rays (d,) of a chunk's distinct elements (3, d each):
        repeats of an element (``columns``) share its rays, so only its first is fitted."""
        self.escaped[start:stop] = escaped[columns]
        keys = self._keys(positions, normals)
        for (hits, rays), cells in zip(self._pooled, keys):
            hits += np.bincount(cells, escaped, len(hits))
            rays += np.bincount(cells, minlength=len(rays)) * float(self.first)
        chosen = np.arange(-start % self._step, stop - start, self._step)   # every step-th of the source
        if isinstance(columns, slice):
            distinct = chosen
        else:   # the chosen that are their element's first repeat
            distinct = columns[np.intersect1d(chosen, np.unique(columns, return_index=True)[1])]
        self._fitted.append((keys[:, distinct], escaped[distinct]))

    def fit(self):
        """Find the scale that spends the budget: ``samples`` rays per element that casts
        (repeats apart) on average."""
        keys = np.concatenate([keys for keys, _ in self._fitted], axis=1)
        escaped = np.concatenate([escaped for _, escaped in self._fitted])
        weights = self._weights(keys, escaped).astype(np.float64)
        target = self.samples * len(weights)
        low, high = 0.0, 1.0
        while self._spent(weights, high) < target and high < 1e12:
            high *= 2.0
        for _ in range(50):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if self._spent(weights, middle) <= target else (low, middle)
        self._scale = low
        self._fitted = []

    def counts(self, positions, normals, escaped):
        """Rays (d,) int64 for distinct elements (3, d each) whose first pass's rays escaped
        ``escaped`` (d,) times."""
        return self._rays(self._weights(self._keys(positions, normals), escaped), self._scale)

    def _keys(self, positions, normals):
        return np.stack([cell_keys(positions, normals, size, bins) for size, bins in CELLS])

    def _weights(self, keys, escaped):
        """sigma^(2/3) of each element's estimate: the spread of rays that minimises the summed
        absolute error (sigma the Bernoulli deviation of the rays' escaping)."""
        pooled = np.zeros(escaped.shape, np.float32)
        for (hits, rays), cells in zip(self._pooled, keys):
            np.maximum(pooled, hits[cells] / np.maximum(rays[cells], 1.0), out=pooled, casting='unsafe')
        share = (np.asarray(escaped, np.float32) + PRIOR_RAYS * pooled) / np.float32(self.first + PRIOR_RAYS)
        return np.cbrt(np.maximum(share * (1.0 - share), 0.0))

    def _rays(self, weights, scale):
        wanted = np.floor(scale * weights / self.first) * self.first
        return np.clip(wanted, self.first, self.most).astype(np.int64)

    def _spent(self, weights, scale):
        rays = self._rays(weights, scale)
        return float(rays.sum() + (self.first * np.count_nonzero(rays > self.first) if self.again else 0))


def cell_keys(positions, normals, size, bins):
    """Each element's cell's bin (d,) uint32 below ``bins`` (a power of two): its position's cube of ``size`` and the
    axis its normal is nearest, with its sign."""
    cube = np.floor(positions / np.float32(size)).astype(np.int64).astype(np.uint32)
    axis = np.argmax(np.abs(normals), axis=0)
    facing = np.take_along_axis(normals, axis[None], axis=0)[0] > 0.0
    side = (2 * axis + facing).astype(np.uint32)
    with np.errstate(over='ignore'):
        key = mix_bits(cube[0] ^ mix_bits(cube[1] ^ mix_bits(cube[2] ^ mix_bits(side + np.uint32(0x9E3779B9)))))
    return key & np.uint32(bins - 1)


def later_bundles(counts, first):
    """The rays after the first pass's, as lists of ``(count, members)``, elements (indices
    into ``counts``) that get ``count`` rays, samples ``first .. count - 1`` each; a list
    holds at most ``RAY_BATCH`` rays (or one element's)."""
    bundle, rays = [], 0
    for count in np.unique(counts[counts > first]):
        members = np.flatnonzero(counts == count)
        per_element = int(count) - first
        while len(members):
            room = max(1, (RAY_BATCH - rays) // per_element)
            bundle.append((int(count), members[:room]))
            rays += per_element * len(members[:room])
            members = members[room:]
            if rays + per_element > RAY_BATCH:
                yield bundle
                bundle, rays = [], 0
    if bundle:
        yield bundle
