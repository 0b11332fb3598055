# SPDX-License-Identifier: GPL-3.0-or-later
"""Shadows for a bake: each light's fraction at each element, computed once and shared by
every method (``kernels.shadows``), with rays from the ray engine.

``shadow_factors`` makes an engine for one call; ``KeptShadows`` (live relighting) keeps an
engine and each light's fractions between re-bakes, and casts again only for a light that
moved or changed its shape, or for every light once a caster may have changed.
"""

from contextlib import nullcontext

from ...kernels.shadows import Occlusion, light_factors
from ..baking.geometry_cache import CACHE, watching
from .engine import RayEngine

# Rays start this far along, in casters' diagonals: measured against Cycles, 1e-6 kept 99.6 %
# of the lit and shadowed vertices as Cycles has them, 1e-4 98.1 % and 1e-3 88 % (leaks at contacts).
RAY_OFFSET = 1e-6


def occlusion(engine):
    """The engine as the kernels' Occlusion, its offset and reach from the casters' size."""
    return Occlusion(engine.cast, RAY_OFFSET * engine.diagonal, 2.0 * engine.diagonal)


def shadow_factors(context, settings, lights, sources, engine=None):
    """Per source, per light: None or its fractions (``kernels.shadows.light_factors``).
    Casts no ray without ``settings.shadows``; uses ``engine`` when given, else makes one for
    the call and removes it."""
    if not settings.shadows or not sources:
        return [light_factors(source, lights, None, settings.shadow_samples) for source in sources]
    with (nullcontext(engine) if engine is not None else RayEngine(context, sources[0].frame)) as rays:
        return [light_factors(source, lights, occlusion(rays), settings.shadow_samples) for source in sources]


class KeptShadows:
    """Shadows kept between bakes of the same objects (live relighting): ``factors`` has the
    signature of ``shadow_factors``.  What is kept is dropped when the frame, the elements,
    the samples or, by the geometry cache's count of foreign changes, any caster may have
    changed; ``close`` removes the engine."""

    def __init__(self):
        self.engine = None
        self._state = None
        self._kept = {}
        self.casts = 0   # lights whose rays were cast, for the tests and the benchmark

    def factors(self, context, settings, lights, sources, engine=None):
        state = (sources[0].frame if sources else None, tuple(source.size for source in sources), settings.shadows,
                 settings.shadow_samples, CACHE.changes)
        if state != self._state or not watching():
            self.close()
            self._state = state
        if settings.shadows and sources and self.engine is None:
            self.engine = RayEngine(context, sources[0].frame)
        kept = {}
        for light in lights:
            key = light.geometry
            if key not in self._kept:
                self._kept[key] = shadow_factors(context, settings, [light], sources, self.engine)
                self.casts += 1
            kept[key] = self._kept[key]
        self._kept = kept
        return [[kept[light.geometry][number][0] for light in lights] for number in range(len(sources))]

    def close(self):
        if self.engine is not None:
            self.engine.close()
        self.engine, self._state, self._kept = None, None, {}
