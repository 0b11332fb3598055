# SPDX-License-Identifier: GPL-3.0-or-later
"""Shadows for a bake: each light's fraction at each element, computed once and shared by
every method (``kernels.shadows``), with rays from the ray engine."""

from contextlib import nullcontext

from ...kernels.shadows import Occlusion, light_factors
from .engine import RayEngine

# Rays start this far along, in casters' diagonals: measured against Cycles, 1e-6 kept 99.6 %
# of the lit and shadowed vertices as Cycles has them, 1e-4 98.1 % and 1e-3 88 % (leaks at contacts).
RAY_OFFSET = 1e-6


def occlusion(engine):
    """The engine as the kernels' Occlusion, its offset and reach from the casters' size."""
    return Occlusion(engine.cast, RAY_OFFSET * engine.diagonal, 2.0 * engine.diagonal)


def shadow_factors(context, settings, lights, sources, engine=None):
    """Per source, per light: None or its fractions (``kernels.shadows.light_factors``).
    Casts no ray without ``settings.shadows``; uses ``engine`` when given (live relighting
    keeps one), else makes one for the call and removes it."""
    if not settings.shadows or not sources:
        return [light_factors(source, lights, None, settings.shadow_samples) for source in sources]
    frame = sources[0].frame
    with (nullcontext(engine) if engine is not None else RayEngine(context, frame)) as rays:
        return [light_factors(source, lights, occlusion(rays), settings.shadow_samples) for source in sources]
