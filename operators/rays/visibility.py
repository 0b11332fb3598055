# SPDX-License-Identifier: GPL-3.0-or-later
"""What rays give a bake, computed once and shared by every method: each light's fraction at
each element (``kernels.shadows``), the world's light (``kernels.world``), and ambient
occlusion, all cast by one ray engine.

``visibility`` makes an engine for one call; ``KeptVisibility`` (live relighting) keeps an
engine, each light's fractions and the world's term between re-bakes, and casts again only
for a light that moved or changed its shape, for a world whose image or mapping changed, or
for everything once a caster may have changed.
"""

from contextlib import nullcontext
from dataclasses import dataclass

from ...kernels.shadows import Occlusion, light_factors
from ...kernels.world import WorldTerm, ambient_occlusion, world_term
from ..baking.geometry_cache import CACHE, watching
from .engine import RayEngine

# Rays start this far along, in casters' diagonals: measured against Cycles, 1e-6 kept 99.6 %
# of the lit and shadowed vertices as Cycles has them, 1e-4 98.1 % and 1e-3 88 % (leaks at contacts).
RAY_OFFSET = 1e-6


def occlusion(engine):
    """The engine as the kernels' Occlusion, its offset and reach from the casters' size."""
    return Occlusion(engine.cast, RAY_OFFSET * engine.diagonal, 2.0 * engine.diagonal)


@dataclass
class Visibility:
    """What rays give one geometry source: per light, None or its fractions; the world's
    light (a ``WorldTerm``) or None."""
    factors: list
    world: WorldTerm = None


def _engine(context, sources, engine, casting):
    """``engine`` when given, else a new one for the call (removed after), or None when
    nothing is cast."""
    if not casting or not sources:
        return nullcontext(None)
    return nullcontext(engine) if engine is not None else RayEngine(context, sources[0].frame)


def visibility(context, settings, lights, world, sources, engine=None):
    """Per source, its Visibility: rays cast only with ``settings.shadows``, with ``engine``
    when given, else with one made for the call; ``world`` (a ``kernels.world.World``) or None."""
    with _engine(context, sources, engine, settings.shadows) as rays:
        blocking = occlusion(rays) if rays is not None else None
        return [Visibility(light_factors(source, lights, blocking, settings.shadow_samples),
                           world_term(source, world, blocking, settings.world_samples).times(world.rgb)
                           if world is not None else None) for source in sources]


def occlusion_values(context, settings, sources, distance):
    """Per source, its ambient occlusion (N,) within ``distance`` world units."""
    with _engine(context, sources, None, True) as rays:
        blocking = occlusion(rays)
        return [ambient_occlusion(source, blocking, settings.world_samples, distance * source.frame.scale)
                for source in sources]


class KeptVisibility:
    """Visibility kept between bakes of the same objects (live relighting): ``terms`` has the
    signature of ``visibility``.  What is kept is dropped when the frame, the elements, the
    samples or, by the geometry cache's count of foreign changes, any caster may have
    changed; a light is cast again when it moves or changes its shape, the world when its
    image or mapping changes (its colour and strength cast nothing); ``close`` removes the
    engine."""

    def __init__(self):
        self.engine = None
        self._state = None
        self._kept = {}
        self.casts = 0   # lights and worlds whose rays were cast, for the tests and the benchmark

    def terms(self, context, settings, lights, world, sources):
        state = (sources[0].frame if sources else None, tuple(source.size for source in sources), settings.shadows,
                 settings.shadow_samples, settings.world_samples, CACHE.changes)
        if state != self._state or not watching():
            self.close()
            self._state = state
        if settings.shadows and sources and self.engine is None:
            self.engine = RayEngine(context, sources[0].frame)
        blocking = occlusion(self.engine) if self.engine is not None else None
        kept = {}
        for light in lights:
            kept[light.geometry] = self._cast(light.geometry, lambda light=light: [
                light_factors(source, [light], blocking, settings.shadow_samples)[0] for source in sources])
        worlds = [None] * len(sources)
        if world is not None:   # kept before its colour and strength, which scale it
            key = ('world', world.signature)
            kept[key] = self._cast(key, lambda: [world_term(source, world, blocking, settings.world_samples)
                                                 for source in sources])
            worlds = [term.times(world.rgb) for term in kept[key]]
        self._kept = kept
        return [Visibility([kept[light.geometry][number] for light in lights], worlds[number])
                for number in range(len(sources))]

    def _cast(self, key, cast):
        if key not in self._kept:
            self._kept[key] = cast()
            self.casts += 1
        return self._kept[key]

    def close(self):
        if self.engine is not None:
            self.engine.close()
        self.engine, self._state, self._kept = None, None, {}
