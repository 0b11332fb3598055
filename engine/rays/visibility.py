# SPDX-License-Identifier: GPL-3.0-or-later
"""What rays give a bake, computed once and shared by every method: each light's fraction at
each element, the world's light and ambient occlusion; and what live relighting keeps of them.
See docs/design.md."""

from dataclasses import dataclass

import numpy as np

from ...kernels.rays import Occlusion, passed_on
from ...kernels.shadows import light_fraction_steps
from ...kernels.world import WorldTerm, ambient_occlusion_steps, world_term_steps
from ..scene.changes import CHANGES, watching
from .raycast import RayEngine

REACH_LIMIT = 1e30   # frame units: a ray's length stays a float32 with room to spare


def occlusion(engine, receivers):
    """The engine as the kernels' Occlusion, its reach twice the diagonal of the box around
    the casters and the baked meshes (``receivers``: their (low, high) in the frame)."""
    low, high = receivers
    if engine.casting:
        low, high = np.minimum(low, engine.low), np.maximum(high, engine.high)
    return Occlusion(engine.cast, min(2.0 * float(np.linalg.norm(high - low)), REACH_LIMIT))


def receivers_box(sources):
    """The (low, high) of the sources' bounding box (the baked meshes'), in their frame."""
    lows, highs = zip(*(source.frame_bounds() for source in sources))
    return np.min(lows, axis=0), np.max(highs, axis=0)


def needed_blockers(settings, lights, world, surfaces_light=False):
    """The blocker sets a bake casts against: every caster (None) for the world, AO and the
    light of the casters' surfaces (``surfaces_light``: emitted or bounced), and each light's
    shadow linking for the lights that cast shadows."""
    if settings.bake_type == 'AO':
        return {None}
    every = {None} if surfaces_light or (settings.shadows and world is not None) else set()
    if not settings.shadows:
        return every
    return {light.blockers for light in lights if light.shadow} | every


@dataclass
class Visibility:
    """What rays give one geometry source: per light, None or its fractions; the world's
    light (a ``WorldTerm``) or None."""
    factors: list
    world: WorldTerm = None


class Engines:
    """The ray engines of a bake (or of a live session), one per set of blockers, made while
    the scene is read (``prepare``); a context manager that removes them all.  ``short_steps``:
    see ``RayEngine``."""

    def __init__(self, short_steps=False):
        self._made = {}
        self._short_steps = short_steps

    def prepare(self, view, sources, blocker_sets, warnings=None, surfaces=False):
        """Make the engines of ``blocker_sets`` (LightLinks, None: every caster) not made yet,
        from the render's view, in the frame of ``sources``; with ``surfaces``, every caster's
        engine keeps its surfaces (bounced light: ``surface_engine``)."""
        for blockers in sorted(blocker_sets, key=repr):
            wanted = surfaces and blockers is None
            if blockers in self._made and wanted and self._made[blockers].surfaces is None:
                self._made.pop(blockers).close()
            if blockers not in self._made:
                self._made[blockers] = RayEngine(view, sources[0].frame, blockers, warnings, self._short_steps,
                                                 wanted)

    def surface_engine(self):
        """The engine of every caster when it keeps their surfaces (``prepare``), else None."""
        engine = self._made.get(None)
        return engine if engine is not None and engine.surfaces is not None else None

    def tree_steps(self):
        """Let Blender build the engines' ray trees now (it does at an engine's first cast),
        yielding before each tree and after the last: the longest steps of a big mesh's bake."""
        for engine in self._made.values():
            yield from engine.tree_steps()

    def blocking(self, sources, blockers=None):
        """The Occlusion, for ``sources``, of the casters ``blockers`` lets through."""
        return occlusion(self._made[blockers], receivers_box(sources))

    def close(self):
        for engine in self._made.values():
            engine.close()
        self._made.clear()

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.close()


def _blocking(settings, sources, engines, blockers=None):
    """The Occlusion for lights with ``blockers``, or None when nothing is cast."""
    if not settings.shadows or not sources:
        return None
    return engines.blocking(sources, blockers)


def visibility_steps(settings, lights, world, sources, engines):
    """Per source, its Visibility, as steps yielding ``(what, fraction of its rays done)``:
    rays cast only with ``settings.shadows``, by ``engines`` (prepared for
    ``needed_blockers``); ``world`` (a ``kernels.world.World``) or None."""
    passes = [light_pass(settings, light, sources, engines) for light in lights]
    if world is not None:
        passes.append(world_pass(settings, world, sources, engines))
    results = yield from cast_passes(passes, sources)
    worlds = [term.times(world.rgb) for term in results.pop()] if world is not None else [None] * len(sources)
    return [Visibility([factors[number] for factors in results], worlds[number]) for number in range(len(sources))]


def light_pass(settings, light, sources, engines):
    """(what, steps of a source): the light's fractions (or None), its shadows cast against
    its blockers (none when it casts no shadow)."""
    blocking = _blocking(settings, sources, engines, light.blockers) if light.shadow else None
    return (f"Shadows of '{light.name}'",
            lambda source: light_fraction_steps(source, light, blocking, settings.shadow_samples))


def world_pass(settings, world, sources, engines):
    """(what, steps of a source): the world's light before its colour (a WorldTerm)."""
    blocking = _blocking(settings, sources, engines)
    return "World light", lambda source: world_term_steps(
        source, world, blocking, settings.world_samples, settings.adaptive_sampling)


def cast_passes(passes, sources):
    """Each pass ``(what, steps of a source)`` over every source, as steps yielding ``(what,
    fraction of all the passes done)``; returns, per pass, its result per source."""
    results, count = [], max(1, len(passes) * len(sources))
    for number, (what, steps_of) in enumerate(passes):
        results.append([])
        for index, source in enumerate(sources):
            first = number * len(sources) + index
            results[-1].append((yield from passed_on(
                steps_of(source), lambda step, first=first: (what, (first + step[0] / max(step[1], 1)) / count))))
    return results


def occlusion_steps(settings, sources, distance, engines):
    """Per source, its ambient occlusion (N,) within ``distance`` world units, as steps
    yielding ``(what, fraction of its rays done)``."""
    blocking = engines.blocking(sources) if sources else None
    (values,) = yield from cast_passes([("Ambient occlusion", lambda source: ambient_occlusion_steps(
        source, blocking, settings.world_samples, distance * source.frame.scale))], sources)
    return values


class KeptTerms:
    """What ``visibility_steps`` gives one list of sources, kept between bakes: a light is cast
    again when it moves or changes its shape or samples, the world when its image, mapping or
    samples change (its colour and strength cast nothing)."""

    def __init__(self):
        self._kept = {}
        self.casts = 0   # lights and worlds whose rays were cast, for the tests and the benchmark

    def terms_steps(self, settings, lights, world, sources, engines):
        """What ``visibility_steps`` gives, as steps, casting only what is not kept."""
        rays = (settings.shadows, settings.shadow_samples)
        wanted = {(light.geometry, rays): light for light in lights}
        world_key = ('world', world.signature, settings.shadows, settings.world_samples,
                     settings.adaptive_sampling) if world else None
        missing = [key for key in wanted if key not in self._kept]
        passes = [light_pass(settings, wanted[key], sources, engines) for key in missing]
        if world is not None and world_key not in self._kept:   # kept before its colour and strength
            missing.append(world_key)
            passes.append(world_pass(settings, world, sources, engines))
        results = yield from cast_passes(passes, sources)
        self.casts += len(missing)
        kept = {key: self._kept[key] for key in list(wanted) + [world_key] if key in self._kept}
        kept.update(zip(missing, results))
        self._kept = kept
        worlds = [term.times(world.rgb) for term in kept[world_key]] if world is not None else [None] * len(sources)
        return [Visibility([kept[(light.geometry, rays)][number] for light in lights], worlds[number])
                for number in range(len(sources))]

    def clear(self):
        self._kept = {}


class KeptVisibility:
    """Visibility kept between bakes of the same objects (live relighting): ``prepare`` and
    ``terms_steps`` do what ``Engines.prepare`` and ``visibility_steps`` do, with its own
    engines, keeping each light's and the world's terms (``KeptTerms``), and for the light of
    the casters' surfaces (``indirect``) what the rays from the elements hit, the terms at
    those hits and the emitters' light.  All is dropped when the frame, the elements or, by
    the count of foreign changes (``CHANGES.shadow_changes``), any caster may have changed;
    ``close`` removes the engines."""

    def __init__(self):
        self.engines = Engines()
        self._state = None
        self._elements = KeptTerms()
        self.nodes = KeptTerms()     # the terms at the nodes the rays hit (``indirect``)
        self.surfaces = {}           # what ``indirect`` keeps: the gather and the emitters' light

    @property
    def casts(self):
        """Lights and worlds whose rays were cast, at the elements and where light bounces."""
        return self._elements.casts + self.nodes.casts

    def prepare(self, view, sources, blocker_sets, warnings=None, surfaces=False):
        """Drop what was kept when the sources or a caster may have changed, then make the
        engines not made yet."""
        state = (sources[0].frame, tuple(source.size for source in sources), CHANGES.shadow_changes)
        if state != self._state or not watching():
            self.close()
            self._state = state
        self.engines.prepare(view, sources, blocker_sets, warnings, surfaces)

    def terms_steps(self, settings, lights, world, sources):
        """What ``visibility_steps`` gives, as steps, casting only what is not kept."""
        return (yield from self._elements.terms_steps(settings, lights, world, sources, self.engines))

    def close(self):
        self.engines.close()
        self._state = None
        self._elements.clear()
        self.nodes.clear()
        self.surfaces = {}
