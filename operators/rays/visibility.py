# SPDX-License-Identifier: GPL-3.0-or-later
"""What rays give a bake, computed once and shared by every method: each light's fraction at
each element (``kernels.shadows``), the world's light (``kernels.world``), and ambient
occlusion, all cast by one ray engine.

``visibility`` makes the engines for one call (one for every caster, and one per set of
shadow-linked blockers); ``KeptVisibility`` (live relighting) keeps the engines, each light's
fractions and the world's term between re-bakes, and casts again only for a light that
moved or changed its shape or blockers, for a world whose image or mapping changed, or for
everything once a caster may have changed.
"""

from dataclasses import dataclass

import numpy as np

from ...kernels.geometry import pieces_bounds
from ...kernels.shadows import Occlusion, light_factors
from ...kernels.world import WorldTerm, ambient_occlusion, world_term
from ..baking.geometry_cache import CACHE, watching
from .engine import RayEngine

# Rays start this far from their element (off its surface, a step into its faces:
# ``kernels.shadows._origins``), in diagonals of the box around the casters and the baked
# meshes.  Measured against Cycles when rays started along themselves, 1e-6 kept 99.6 % of the
# lit and shadowed vertices as Cycles has them, 1e-4 98.1 % and 1e-3 88 % (leaks at contacts);
# started off the surface, the joined Sponza's face corners agree on 99.81, 99.70 and 99.67 %
# under a point, a sun and a spot (99.80, 99.69 and 99.67 % along themselves).
RAY_OFFSET = 1e-6


def occlusion(engine, receivers):
    """The engine as the kernels' Occlusion: its offset a fraction of the diagonal of the box
    around the casters and the baked meshes (``receivers``: their (low, high) in the frame),
    its reach twice that diagonal.  The baked meshes are usually casters too, so this is the
    casters' box; a light's linked blockers can be small, or stand far from what they shadow."""
    low, high = receivers
    if engine.casting:
        low, high = np.minimum(low, engine.low), np.maximum(high, engine.high)
    diagonal = float(np.linalg.norm(high - low))
    return Occlusion(engine.cast, RAY_OFFSET * diagonal, 2.0 * diagonal)


def receivers_box(sources):
    """The (low, high) of the baked meshes' bounding box, in their frame."""
    low, high = pieces_bounds([piece for source in sources for piece in source.pieces])
    return sources[0].frame.point(low), sources[0].frame.point(high)


@dataclass
class Visibility:
    """What rays give one geometry source: per light, None or its fractions; the world's
    light (a ``WorldTerm``) or None."""
    factors: list
    world: WorldTerm = None


class Engines:
    """The ray engines of a bake (or of a live session): one for every caster, and one per
    set of shadow-linked blockers a light has, each made when first needed; a context
    manager that removes them all."""

    def __init__(self):
        self._made = {}

    def blocking(self, context, sources, blockers=None):
        """The Occlusion, for ``sources``, of the casters ``blockers`` (a LightLinks, None: all)
        lets through."""
        if blockers not in self._made:
            self._made[blockers] = RayEngine(context, sources[0].frame, blockers)
        return occlusion(self._made[blockers], receivers_box(sources))

    def close(self):
        for engine in self._made.values():
            engine.close()
        self._made.clear()

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.close()


def _blocking(context, settings, sources, engines, blockers=None):
    """The Occlusion for lights with ``blockers``, or None when nothing is cast."""
    if not settings.shadows or not sources:
        return None
    return engines.blocking(context, sources, blockers)


def visibility(context, settings, lights, world, sources):
    """Per source, its Visibility: rays cast only with ``settings.shadows``, by engines made
    for the call; ``world`` (a ``kernels.world.World``) or None."""
    with Engines() as engines:
        per_light = [light_factors_of(context, settings, light, sources, engines) for light in lights]
        blocking = _blocking(context, settings, sources, engines)
        return [Visibility([factors[number] for factors in per_light],
                           world_term(source, world, blocking, settings.world_samples).times(world.rgb)
                           if world is not None else None) for number, source in enumerate(sources)]


def light_factors_of(context, settings, light, sources, engines):
    """Per source, the light's fractions (or None), its shadows cast against its blockers."""
    blocking = _blocking(context, settings, sources, engines, light.blockers)
    return [light_factors(source, [light], blocking, settings.shadow_samples)[0] for source in sources]


def occlusion_values(context, settings, sources, distance):
    """Per source, its ambient occlusion (N,) within ``distance`` world units."""
    with Engines() as engines:
        blocking = engines.blocking(context, sources) if sources else None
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
        self.engines = Engines()
        self._state = None
        self._kept = {}
        self.casts = 0   # lights and worlds whose rays were cast, for the tests and the benchmark

    def terms(self, context, settings, lights, world, sources):
        state = (sources[0].frame if sources else None, tuple(source.size for source in sources), settings.shadows,
                 settings.shadow_samples, settings.world_samples, CACHE.changes)
        if state != self._state or not watching():
            self.close()
            self._state = state
        kept = {}
        for light in lights:
            kept[light.geometry] = self._cast(light.geometry, lambda light=light: light_factors_of(
                context, settings, light, sources, self.engines))
        worlds = [None] * len(sources)
        if world is not None:   # kept before its colour and strength, which scale it
            key = ('world', world.signature)
            blocking = _blocking(context, settings, sources, self.engines)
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
        self.engines.close()
        self._state, self._kept = None, {}
