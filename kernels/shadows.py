# SPDX-License-Identifier: GPL-3.0-or-later
"""Shadows: the fraction of each light that reaches each element, for every method alike.
See docs/design.md."""

import numpy as np

from .rays import FACTOR_DTYPE, RAY_BATCH, escaping_rays, finished, ray_chunks

REFINE = 4            # a penumbra's samples, as a multiple of the base samples


def needs_samples(light):
    """Whether a light without shadows still needs its samples: a cone or spread per direction."""
    shape = light.shape
    return shape is not None and getattr(shape, 'attenuated', False)


def light_factors(source, lights, occlusion=None, samples=16):
    """Per prepared light, None (all of it reaches every element) or its fractions (N,) in [0, 1]."""
    return [finished(light_fraction_steps(source, light, occlusion, samples)) for light in lights]


def light_fraction_steps(source, light, occlusion=None, samples=16):
    """``light_factors`` of one light as steps: yields ``(done, total)`` elements after each
    batch of rays, and returns None or the fractions."""
    if occlusion is None and not needs_samples(light):
        return None
    return (yield from _fractions(source, light, occlusion, 1 if light.shape is None else samples))


def _fractions(source, light, occlusion, count):
    out = np.empty(source.size, FACTOR_DTYPE)
    for start, stop, positions, normals, offsets, _, columns in ray_chunks(source, count):
        fraction, mixed = _sampled_fraction(light, positions, normals, offsets, occlusion, count)
        if light.shape is not None and occlusion is not None and mixed.any():
            refined = np.flatnonzero(mixed)
            step = max(1, RAY_BATCH // (REFINE * count))
            for first in range(0, len(refined), step):
                yield start, source.size   # a batch of rays at a time, the last one cast
                chosen = refined[first:first + step]
                fraction[chosen] = _sampled_fraction(light, positions[:, chosen], normals[:, chosen],
                                                     offsets[:, chosen], occlusion, REFINE * count)[0]
        out[start:stop] = np.clip(fraction, 0.0, 1.0)[columns]
        yield stop, source.size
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
