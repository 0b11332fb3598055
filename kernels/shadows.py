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
only the cones and spreads are sampled.  Only elements a light reaches get rays.  A ray
starts a little off its element's surface and into the faces around it (``_origins``), so
that neither its own surface nor one it touches (a wall on a floor) is in its way by mistake;
how little is the element's own (``geometry.ray_offsets``), whatever else the scene holds.
"""

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable

import numpy as np

from .vectors import row_hashes

RAY_BATCH = 1 << 20   # rays at once: about 30 bytes each, so memory stays bounded
REFINE = 4            # a penumbra's samples, as a multiple of the base samples
FACTOR_DTYPE = np.float16


@dataclass(frozen=True)
class Occlusion:
    """A ray caster in the bake's frame: ``cast(origins (n, 3), directions (n, 3), lengths (n,))``
    float32, returns hits (n,) bool; rays go at most ``reach`` (beyond every caster)."""
    cast: Callable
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
    """(start, stop, positions, normals, offsets, columns) of consecutive chunks of ``source``,
    each small enough that ``count`` rays per element stay within ``RAY_BATCH``: the chunk's
    distinct elements (3, d) with where their rays start from them (3, d; ``_origins``),
    and each element's column among them (an index array (k,), or a whole slice when the
    source's elements never repeat).  Face corners of one vertex with one normal (on a flat
    face, or a smooth surface) draw the same rays, so they are one element to the rays when
    each has several: a flat-shaded mesh's corners then cost about its vertices' rays."""
    chunk = max(1, min(RAY_BATCH // count, source.size))
    buffers = SimpleNamespace(p=np.empty((3, chunk), np.float32), n=np.empty((3, chunk), np.float32),
                              ways=np.empty((3, chunk), np.float32), rows=np.empty((chunk, 3), np.float32),
                              scratch=np.empty(chunk, np.float32), spacing=np.empty(chunk, np.float32))
    for start in range(0, source.size, chunk):
        stop = min(start + chunk, source.size)
        positions, normals = source.fill(start, stop, buffers)
        offsets = source.start_offsets(start, stop, buffers, positions)
        if count > 1 and getattr(source, 'may_repeat', False):   # one ray costs about what finding repeats does
            yield (start, stop, *distinct_elements(positions, normals, offsets))
        else:
            yield start, stop, positions, normals, offsets, slice(None)


def distinct_elements(*arrays):
    """The distinct columns of ``arrays`` (3, k each) together, bit for bit, each array's,
    and each column's index among them (k,).  Sorted by a 64-bit hash of the values' bits
    (``row_hashes``), checked bit for bit after."""
    rows = np.ascontiguousarray(np.concatenate(arrays).T)
    _, first, columns = np.unique(row_hashes(rows), return_index=True, return_inverse=True)
    columns = columns.reshape(-1)
    if not np.array_equal(rows[first[columns]], rows):   # two elements with one hash: bytes decide
        keys = rows.view(np.dtype((np.void, rows.itemsize * rows.shape[1]))).ravel()
        _, first, columns = np.unique(keys, return_index=True, return_inverse=True)
        columns = columns.reshape(-1)
    return (*(array[:, first] for array in arrays), columns)


def _fractions(source, light, occlusion, count):
    out = np.empty(source.size, FACTOR_DTYPE)
    for start, stop, positions, normals, offsets, columns in ray_chunks(source, count):
        fraction, mixed = _sampled_fraction(light, positions, normals, offsets, occlusion, count)
        if light.shape is not None and occlusion is not None and mixed.any():
            refined = np.flatnonzero(mixed)
            step = max(1, RAY_BATCH // (REFINE * count))
            for first in range(0, len(refined), step):
                chosen = refined[first:first + step]
                fraction[chosen] = _sampled_fraction(light, positions[:, chosen], normals[:, chosen],
                                                     offsets[:, chosen], occlusion, REFINE * count)[0]
        out[start:stop] = np.clip(fraction, 0.0, 1.0)[columns]
    return out


def _sampled_fraction(light, positions, normals, offsets, occlusion, count):
    """The fraction of ``light`` reaching each element (k,) from ``count`` samples, and
    whether its rays disagreed (k,) bool."""
    if light.shape is None:
        directions, lengths, shares = light.ray_to(positions, normals)
    else:
        directions, lengths, shares = light.shape.samples(positions, normals, count)
    escaping = escaping_rays(positions, normals, offsets, directions, lengths, shares, occlusion)
    cast = shares > 0.0
    mixed = (escaping < 1.0).any(axis=0, where=cast) & (escaping > 0.0).any(axis=0, where=cast)
    return (shares * escaping).sum(axis=0), mixed


def escaping_rays(positions, normals, offsets, directions, lengths, shares, occlusion):
    """1 where a ray (3, S, k) with a share escapes (or nothing occludes), 0 where it hits,
    (S, k).  Rays start at ``offsets`` (3, k; ``_origins``) from their elements."""
    visible = np.ones(shares.shape, np.float32)
    if occlusion is None:
        return visible
    cast = shares > 0.0
    margins = np.sqrt(np.einsum('ij,ij->j', offsets, offsets))
    if cast.all():   # every ray (the world's, mostly): no gathering
        origins = _origins(positions[:, None, :], normals[:, None, :], offsets[:, None, :], directions)
        hits = _cast(occlusion, origins.reshape(3, -1).T, directions.reshape(3, -1).T, lengths.reshape(-1),
                     np.broadcast_to(margins, shares.shape).reshape(-1))
        return np.where(hits, 0.0, 1.0).astype(np.float32).reshape(shares.shape)
    if not cast.any():
        return visible
    sample, element = np.nonzero(cast)
    rays = directions[:, sample, element]
    origins = _origins(positions[:, element], normals[:, element], offsets[:, element], rays)
    hits = _cast(occlusion, origins.T, rays.T, lengths[sample, element], margins[element])
    visible[sample, element] = np.where(hits, 0.0, 1.0)
    return visible


def _origins(positions, normals, offsets, rays):
    """Where rays (3, ...) start: at their element's offset (off its surface, and a step into
    the faces around: ``MeshPiece.fill_ways`` times ``geometry.ray_offsets``), on the side of
    its normal the ray leaves (along the ray where the normal is zero).  A floor's corner at
    a wall's foot lies on the wall: started off the floor alone, its rays would start on the
    wall, which stops them all; along themselves, those into the wall would start behind it
    and escape (ambient occlusion 1.9 times Cycles' on the Sponza's floor)."""
    side = np.einsum('i...,i...->...', normals, rays)   # only its sign: no unit normal needed
    lift = np.where(side < 0.0, -offsets, offsets)
    size = np.sqrt(np.einsum('i...,i...->...', offsets, offsets))
    return positions + np.where(np.any(normals != 0.0, axis=0), lift, rays * size)


def _cast(occlusion, origins, rays, lengths, margins):
    """Hits (n,) of rays (n, 3) from ``origins`` (n, 3), no longer than ``lengths`` (n,) less
    their start's ``margins`` (n,) at either end, nor than the occlusion's reach."""
    reach = np.minimum(lengths, np.float32(occlusion.reach)) - np.float32(2.0) * margins
    return occlusion.cast(np.ascontiguousarray(origins, np.float32), np.ascontiguousarray(rays, np.float32),
                          np.ascontiguousarray(np.maximum(reach, 0.0), np.float32))
