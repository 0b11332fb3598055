# SPDX-License-Identifier: GPL-3.0-or-later
"""Shadows: the fraction of each light that reaches each element, for every method alike.

A hard light is one ray per element, towards the light; a soft light one ray per sample of
its shape (``light_shapes``), and where those rays disagree (some escape, some hit: the
element is in a penumbra) ``REFINE`` times as many, the first ones among them (the sample
sequence goes on).  Fully lit and fully shadowed elements, most of them, cost the base
samples; penumbrae, where the noise is, get the refined count.  The fraction is ``sum(share v)`` over an element's samples,
a sample's share of the light's value (a spot's cone and an area light's spread, which
Cycles takes per direction, are in it) and ``v`` 1 where its ray escapes.  It multiplies the light's value in the kernels (``Shader.shade``'s ``factors``),
stored as float16 (two bytes per element and light, a relative precision of 5e-4).  Rays are cast by whoever hands
in an ``Occlusion`` (in Blender, the ray engine); without one, nothing is in the way and
only the cones and spreads are sampled.  Only elements a light reaches get rays.
"""

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable

import numpy as np

RAY_BATCH = 1 << 20   # rays at once: about 30 bytes each, so memory stays bounded
REFINE = 4            # a penumbra's samples, as a multiple of the base samples
FACTOR_DTYPE = np.float16


@dataclass(frozen=True)
class Occlusion:
    """A ray caster in the bake's frame: ``cast(origins (n, 3), directions (n, 3), lengths (n,))``
    float32, returns hits (n,) bool; rays start ``offset`` along their direction (so a
    surface does not shadow itself) and go at most ``reach`` (beyond every caster)."""
    cast: Callable
    offset: float
    reach: float


def needs_samples(light):
    """Whether a light without shadows still needs its samples: a cone or spread per direction."""
    shape = light.shape
    return shape is not None and getattr(shape, 'attenuated', False)


def light_factors(source, lights, occlusion=None, samples=16):
    """Per prepared light, None (all of it reaches every element) or its fractions (N,) in [0, 1]."""
    factors = []
    for light in lights:
        if occlusion is None and not needs_samples(light):
            factors.append(None)
            continue
        count = 1 if light.shape is None else samples
        factors.append(_fractions(source, light, occlusion, count))
    return factors


def ray_chunks(source, count):
    """(start, stop, positions, normals, columns) of consecutive chunks of ``source``, each
    small enough that ``count`` rays per element stay within ``RAY_BATCH``: the chunk's
    distinct elements (3, d) and each element's column among them (an index array (k,), or
    a whole slice when the source's elements never repeat).  Face corners of one vertex
    with one normal (on a flat face, or a smooth surface) draw the same rays, so they are
    one element to the rays when each has several: a flat-shaded mesh's corners then cost
    about its vertices' rays."""
    chunk = max(1, min(RAY_BATCH // count, source.size))
    buffers = SimpleNamespace(p=np.empty((3, chunk), np.float32), n=np.empty((3, chunk), np.float32),
                              rows=np.empty((chunk, 3), np.float32), scratch=np.empty(chunk, np.float32))
    for start in range(0, source.size, chunk):
        stop = min(start + chunk, source.size)
        positions, normals = source.fill(start, stop, buffers)
        if count > 1 and getattr(source, 'may_repeat', False):   # one ray costs about what finding repeats does
            yield (start, stop, *distinct_elements(positions, normals))
        else:
            yield start, stop, positions, normals, slice(None)


def distinct_elements(positions, normals):
    """The distinct columns of ``positions`` and ``normals`` (3, k) together, bit for bit, and
    each column's index among them (k,).  Sorted by a 64-bit hash of the six values' bits
    (sorting the bytes themselves is 20 times slower), checked bit for bit after."""
    rows = np.ascontiguousarray(np.concatenate([positions, normals]).T)
    bits = rows.view(np.uint32 if rows.itemsize == 4 else np.uint64).astype(np.uint64)
    key = np.zeros(len(rows), np.uint64)
    for column in bits.T:   # FNV-style: multiply by an odd constant, mix in the next value
        key = (key ^ column) * np.uint64(0x100000001B3)
        key ^= key >> np.uint64(29)
    _, first, columns = np.unique(key, return_index=True, return_inverse=True)
    columns = columns.reshape(-1)
    if not np.array_equal(rows[first[columns]], rows):   # two elements with one hash: bytes decide
        keys = rows.view(np.dtype((np.void, rows.itemsize * rows.shape[1]))).ravel()
        _, first, columns = np.unique(keys, return_index=True, return_inverse=True)
        columns = columns.reshape(-1)
    return positions[:, first], normals[:, first], columns


def _fractions(source, light, occlusion, count):
    out = np.empty(source.size, FACTOR_DTYPE)
    for start, stop, positions, normals, columns in ray_chunks(source, count):
        fraction, mixed = _sampled_fraction(light, positions, normals, occlusion, count)
        if light.shape is not None and occlusion is not None and mixed.any():
            refined = np.flatnonzero(mixed)
            step = max(1, RAY_BATCH // (REFINE * count))
            for first in range(0, len(refined), step):
                chosen = refined[first:first + step]
                fraction[chosen] = _sampled_fraction(light, positions[:, chosen], normals[:, chosen], occlusion,
                                                     REFINE * count)[0]
        out[start:stop] = np.clip(fraction, 0.0, 1.0)[columns]
    return out


def _sampled_fraction(light, positions, normals, occlusion, count):
    """The fraction of ``light`` reaching each element (k,) from ``count`` samples, and
    whether its rays disagreed (k,) bool."""
    if light.shape is None:
        directions, lengths, shares = light.ray_to(positions, normals)
    else:
        directions, lengths, shares = light.shape.samples(positions, normals, count)
    escaping = escaping_rays(positions, directions, lengths, shares, occlusion)
    cast = shares > 0.0
    mixed = (escaping < 1.0).any(axis=0, where=cast) & (escaping > 0.0).any(axis=0, where=cast)
    return (shares * escaping).sum(axis=0), mixed


def escaping_rays(positions, directions, lengths, shares, occlusion):
    """1 where a ray with a share escapes (or nothing occludes), 0 where it hits, (S, k)."""
    visible = np.ones(shares.shape, np.float32)
    if occlusion is None:
        return visible
    cast = shares > 0.0
    if cast.all():   # every ray (the world's, mostly): no gathering
        rays = np.ascontiguousarray(directions.reshape(3, -1).T, np.float32)
        starts = np.broadcast_to(positions[:, None, :], directions.shape).reshape(3, -1).T
        hits = _cast(occlusion, starts, rays, lengths.reshape(-1))
        return np.where(hits, 0.0, 1.0).astype(np.float32).reshape(shares.shape)
    if not cast.any():
        return visible
    sample, element = np.nonzero(cast)
    rays = np.ascontiguousarray(directions[:, sample, element].T, np.float32)
    hits = _cast(occlusion, positions[:, element].T, rays, lengths[sample, element])
    visible[sample, element] = np.where(hits, 0.0, 1.0)
    return visible


def _cast(occlusion, starts, rays, lengths):
    """Hits (n,) of rays (n, 3) from ``starts`` (n, 3), moved off the surface by the offset."""
    offset = np.float32(occlusion.offset)
    origins = np.ascontiguousarray(starts + rays * offset, np.float32)
    reach = np.minimum(lengths, np.float32(occlusion.reach)) - np.float32(2.0) * offset
    return occlusion.cast(origins, rays, np.ascontiguousarray(np.maximum(reach, 0.0), np.float32))
