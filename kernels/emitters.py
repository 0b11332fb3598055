# SPDX-License-Identifier: GPL-3.0-or-later
"""Emissive surfaces as lights, as Cycles' mesh lights light a diffuse bake: every caster
triangle that emits is sampled over its area by its power, with a shadow ray per sample, so
that a small bright emitter (a neon tube) does not speckle as rays that happen to hit it
would.  See docs/design.md."""

from dataclasses import dataclass
import math

import numpy as np

from .light_shapes import polygon_integral, rotated_points
from .geometry import ray_offsets
from .rays import escaping_rays, ray_chunks

EMITTER_SEED = 11
# Up to this many (emitting triangle, element) pairs a bake (0.3 us each on this machine),
# the emitters' light is exact where nothing is in the way, the samples giving only the share
# that gets through (as the soft lights'); beyond, sampled, with their noise.
CLOSED_FORM_PAIRS = 3 * 10 ** 7
PAIRS = 1 << 17   # pairs of the exact light at a time
REFINE = 4   # a penumbra's samples, as a multiple of the base samples


@dataclass
class Emitters:
    """The emitting triangles: corners (E, 3, 3), unit face normals (E, 3), radiance (E, 3)
    (colour times strength), areas (E,), mean side lengths (E,), each one's share of their
    power (E,) and its cumulative, and whether it emits from its front only (E,): both sides
    of a face emit in Cycles, but inside a closed mesh the light of the inner side stays."""
    corners: np.ndarray
    normals: np.ndarray
    radiance: np.ndarray
    areas: np.ndarray
    spacing: np.ndarray
    cumulative: np.ndarray
    shares: np.ndarray
    one_sided: np.ndarray

    @classmethod
    def of(cls, corners, radiance, one_sided):
        """The emitters among triangles (T, 3, 3) of ``radiance`` (T, 3) (``one_sided`` (T,): of
        a closed mesh), or None when none emits."""
        emitting = np.flatnonzero(radiance.max(axis=1) > 0.0)
        if not len(emitting):
            return None
        corners, radiance = corners[emitting].astype(np.float64), radiance[emitting].astype(np.float64)
        crossed = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        area = 0.5 * np.linalg.norm(crossed, axis=1)
        power = area * radiance.sum(axis=1)
        if not power.sum() > 0.0:
            return None
        normals = crossed / np.maximum(2.0 * area, 1e-300)[:, None]
        sides = np.linalg.norm(corners[:, [1, 2, 0]] - corners, axis=2).mean(axis=1)
        cumulative = np.cumsum(power) / power.sum()
        return cls(corners.astype(np.float32), normals.astype(np.float32), radiance.astype(np.float32), area,
                   sides.astype(np.float32), cumulative, np.diff(cumulative, prepend=0.0), one_sided[emitting])

    @property
    def size(self):
        return len(self.corners)


def emitted_light_steps(source, emitters, occlusion, samples):
    """Per element of ``source``, the light (3, N) float32 its faces' side receives from the
    emitters, as a diffuse bake's (irradiance over pi): from ``samples`` points over them
    (stratified, chosen by power; ``REFINE`` times as many where their shadow rays disagree),
    each with a shadow ray (``occlusion`` None: none), or up to ``CLOSED_FORM_PAIRS`` exact,
    with the share of those rays that get through; as steps yielding ``(done, total)``."""
    out = np.zeros((3, source.size), np.float32)
    exact = emitters.size * source.size <= CLOSED_FORM_PAIRS
    for start, stop, positions, normals, offsets, _, columns in ray_chunks(source, REFINE * samples):
        light, mixed = _sampled(emitters, positions, normals, offsets, occlusion, samples, exact)
        if mixed.any():   # a penumbra: more samples
            light[:, mixed] = _sampled(emitters, positions[:, mixed], normals[:, mixed], offsets[:, mixed],
                                       occlusion, REFINE * samples, exact)[0]
        out[:, start:stop] = light[:, columns]
        yield stop, source.size
    return out


def _sampled(emitters, positions, normals, offsets, occlusion, samples, exact):
    """The emitters' light (3, k) at elements from ``samples`` points each (``exact``: the
    unoccluded light exactly, times the share of it the points' shadow rays let through),
    and whether their shadow rays disagreed (k,)."""
    first, second = _strata(samples, positions)
    previous = emitters.cumulative - emitters.shares
    chosen = np.minimum(np.searchsorted(emitters.cumulative, first, side='right'), emitters.size - 1)
    within = np.clip((first - previous[chosen]) / emitters.shares[chosen], 0.0, 1.0)
    points = _on_triangles(emitters.corners[chosen], within.astype(np.float32), second)
    toward = points - positions[:, None, :]
    distance = np.sqrt(np.einsum('isk,isk->sk', toward, toward))
    directions = toward / np.maximum(distance, np.float32(1e-30))
    receiving = np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0)
    facing = -np.einsum('ski,isk->sk', emitters.normals[chosen], directions)   # > 0: its front is seen
    emitting = np.where(emitters.one_sided[chosen], np.maximum(facing, 0.0), np.abs(facing))
    # Each sample's estimate: radiance * cos * cos' / d^2 over its density (power share / area).
    estimate = (receiving * emitting / np.maximum(distance * distance, np.float32(1e-30))
                * (emitters.areas[chosen] / emitters.shares[chosen])).astype(np.float32)
    escaping = escaping_rays(positions, normals, offsets, directions,
                             _short_of(points, distance, np.abs(facing), emitters.spacing[chosen]), estimate,
                             occlusion)
    cast = estimate > 0.0
    mixed = (escaping < 1.0).any(axis=0, where=cast) & (escaping > 0.0).any(axis=0, where=cast)
    seen = np.einsum('ski,sk->ik', emitters.radiance[chosen], estimate * escaping)
    if not exact:
        return seen / np.float32(samples * math.pi), mixed
    free = np.einsum('ski,sk->ik', emitters.radiance[chosen], estimate).sum(axis=0)
    fraction = np.where(free > 0.0, seen.sum(axis=0) / np.where(free > 0.0, free, 1.0), 1.0)
    return _unoccluded(emitters, positions, normals) * fraction.astype(np.float32), mixed


def _short_of(points, distance, emitting, spacing):
    """How far (S, k) a shadow ray goes towards its point on an emitter: short of it by the
    point's ray offset (``ray_offsets``) over the cosine it meets the emitter at, so that a
    grazing ray stops off the emitter's plane, not on it (where it would hit it)."""
    clearance = ray_offsets(points.reshape(3, -1), np.broadcast_to(spacing, distance.shape).reshape(-1))
    stop = clearance.reshape(distance.shape) / np.maximum(emitting, np.float32(1e-3))
    return np.maximum(distance - np.maximum(stop, np.float32(1e-4) * distance), 0.0)


def _unoccluded(emitters, positions, normals):
    """The emitters' light (3, k) at elements with nothing in the way, exactly: Lambert's
    formula over each triangle (a closed mesh's from its front only), over pi; about
    ``PAIRS`` (triangle, element) pairs at a time."""
    light = np.zeros((3, positions.shape[1]), np.float64)
    corners = np.moveaxis(emitters.corners.astype(np.float64), 0, -1)   # (3 corners, 3, E)
    points, facing = positions.astype(np.float64), normals.astype(np.float64)
    step = max(1, PAIRS // max(positions.shape[1], 1))
    for first in range(0, emitters.size, step):
        block = slice(first, first + step)
        count = len(emitters.corners[block])
        pairs = np.repeat(corners[:, :, block], positions.shape[1], axis=2)           # (3, 3, b * k)
        seen = np.abs(polygon_integral(np.moveaxis(pairs, 0, 1), np.tile(points, count), np.tile(facing, count)))
        seen = seen.reshape(count, -1)
        front = np.einsum('ei,eik->ek', emitters.normals[block].astype(np.float64),
                          points[None] - emitters.corners[block, 0, :, None].astype(np.float64)) > 0.0
        seen *= np.where(emitters.one_sided[block, None], front, True)
        light += emitters.radiance[block].astype(np.float64).T @ seen
    return (light / math.pi).astype(np.float32)


def _on_triangles(corners, first, second):
    """Points (3, S, k) spread evenly over triangles (S, k, 3, 3) by two numbers in [0, 1)."""
    root = np.sqrt(first)[..., None]
    along = (1.0 - root) * corners[..., 0, :] + root * (1.0 - second[..., None]) * corners[..., 1, :] \
        + root * second[..., None] * corners[..., 2, :]
    return np.moveaxis(along, -1, 0)


def _strata(samples, positions):
    """Two numbers in [0, 1) per sample and element (S, k each): the first one in each of
    ``samples`` equal strata, at its own place in it (it chooses the emitter by power: R2's
    first numbers cluster, four by four at 16), the second R2's; rotated per element."""
    first, second = rotated_points(samples, positions, EMITTER_SEED)
    strata = np.arange(samples, dtype=np.float32)[:, None]
    return np.minimum((strata + first) / np.float32(samples), np.float32(1.0 - 2 ** -24)), second
