# SPDX-License-Identifier: GPL-3.0-or-later
"""Light from the casters' surfaces: what emissive surfaces give (``kernels.emitters``), and
what bounces (``kernels.bounce``): rays from the baked elements that keep what they hit, the
light at those hits from the bake's own lights, world and emitters, and its bounces.  See
docs/design.md."""

from dataclasses import replace

import numpy as np

from ...kernels.bounce import HitCaster, gather_steps_all
from ...kernels.emitters import emitted_light_steps
from ...kernels.methods import build_kernel
from ...kernels.rays import passed_on
from ...kernels.shading import Shader
from ..errors import Message
from .visibility import occlusion, receivers_box, visibility_steps

NODE_SAMPLES_LEAST = 8   # world rays at a node
NODE_SHADOW_SAMPLES_LEAST = 4   # rays to a soft light at a node


def surface_light_steps(settings, sources, lights, scene_lights, world, engines, warnings, kept=None):
    """Per source, the light (3, N) float32 its elements receive from the casters' surfaces
    (emitted, and with ``settings.bounces`` bounced, then with a uniform world's light from the
    same rays where ``shares_world_rays``; None when there is neither), as steps
    yielding ``(what, fraction done)``.  ``lights`` as prepared for the bake, ``scene_lights``
    as read; the bounces' light is the exact cosine's, whatever the bake's method.  ``kept``
    (live relighting's ``KeptVisibility``) keeps the rays' hits, the emitters' light and each
    light's terms where light bounces: a moved light casts only its own shadow rays."""
    engine = engines.surface_engine()
    emitters = engine.surfaces.emitters if engine is not None else None
    if engine is None or not (settings.bounces_light or emitters is not None):
        return None
    before = kept.surfaces if kept is not None else {}
    after = {}

    def reuse(key, steps):
        """What ``steps`` give, or what was kept under ``key``; kept again."""
        after[key] = before[key] if key in before else (yield from steps())
        return after[key]

    rays = (settings.shadows, settings.shadow_samples)
    light = []
    for number, source in enumerate(sources):
        light.append((yield from reuse(('emitted', number, rays), lambda source=source, number=number: _emitted(
            settings, source, emitters, engines, lambda done: (number + done) / len(sources) / 2))))
    if settings.bounces_light:
        _linking_warnings(lights, warnings)
        gather_key = ('gather', settings.bounces, settings.world_samples)
        sky_colour = np.asarray(world.rgb, np.float32) if shares_world_rays(settings, world, engines) else None
        shaders = _term_shaders(scene_lights, settings)
        if gather_key in before:   # a re-bake: the light at every node again, what is kept kept
            gather = after[gather_key] = before[gather_key]
            terms = yield from _node_terms(settings, gather.node_source(sources[0].frame), lights, world, engines,
                                           shaders, emitters, kept.nodes, gather if sky_colour is not None else None)
            brought = gather.light_of_terms(terms)
        else:
            if kept is not None:
                kept.nodes.clear()   # other nodes
            gather = after[gather_key] = yield from passed_on(gather_steps_all(
                sources, HitCaster(engine.cast_faces, occlusion(engine, receivers_box(sources)).reach),
                engine.surfaces, settings.bounces, settings.world_samples, node_settings(settings).world_samples,
                lambda nodes, with_world: _node_light(settings, nodes, lights, world if with_world else None, engines,
                                                      shaders, emitters),
                sky_colour),
                lambda step: ("Bounced light", 0.5 + 0.5 * step[0] / max(step[1], 1)))
            brought = gather.light(gather.direct, keep=kept is not None)
        light = [own + bounced for own, bounced in zip(light, brought)]
        if sky_colour is not None:   # the world's light at the elements, from the same rays
            light = [own + sky_colour.reshape(3, 1) * share for own, share in zip(light, gather.sky)]
    if kept is not None:
        kept.surfaces = after
    return light


def shares_world_rays(settings, world, engines):
    """Whether the world's light at the baked elements comes from the rays that gather the
    bounced light (``gather_steps``), not rays of its own: a uniform world, shadowed, when
    light bounces."""
    return bool(settings.bounces_light and settings.shadows and world is not None and world.uniform
                and engines.surface_engine() is not None)


def node_settings(settings):
    """The settings of the rays where light bounces: a quarter of the World Samples and of the
    Shadow Samples, at least ``NODE_SAMPLES_LEAST`` and ``NODE_SHADOW_SAMPLES_LEAST`` (never
    more than the settings'), since a node's light reaches the bake averaged over the many
    rays that hit around it."""
    def quarter(samples, least):
        return min(samples, max(least, samples // 4))
    return replace(settings, world_samples=quarter(settings.world_samples, NODE_SAMPLES_LEAST),
                   shadow_samples=quarter(settings.shadow_samples, NODE_SHADOW_SAMPLES_LEAST))


def _term_shaders(scene_lights, settings):
    """Shaders of the exact cosine, one per light and one of the world, so that each term of
    the light where it bounces is known apart (``Gather.light_of_terms``)."""
    kernel = build_kernel('REFERENCE')
    return [Shader(kernel, [light], threads=settings.threads) for light in scene_lights], \
        Shader(kernel, [], threads=settings.threads)


def _node_terms(settings, nodes, lights, world, engines, shaders, emitters, kept_terms=None, gather=None):
    """The light at ``nodes`` (a source) term by term, each (n, 3) float32: each light's, the
    world's and the emitters' (where there are), the world through ``kept_terms`` (a
    ``KeptTerms``) when given, and at the nodes that gather from their own rays (``gather``'s
    ``own_sky``) when given, as steps."""
    at_nodes = node_settings(settings)
    terms = kept_terms.terms_steps(at_nodes, lights, world, [nodes], engines) if kept_terms is not None else \
        visibility_steps(at_nodes, lights, world, [nodes], engines)
    (visible,) = yield from passed_on(terms, lambda step: ("Light where it bounces", step[1]))
    light_shaders, world_shader = shaders
    rows = [shader.shade(nodes, factors=[factors])[:, :3] for shader, factors in zip(light_shaders, visible.factors)]
    if visible.world is not None:
        rows.append(world_shader.shade(nodes, world=visible.world)[:, :3])
        if gather is not None:   # as the first bake lit them
            rows[-1][gather.gathering] = gather.own_sky[:, None] * np.asarray(world.rgb, np.float32)
    if emitters is not None:
        rows.append((yield from _emitted(settings, nodes, emitters, engines, lambda done: done)).T)
    return [np.ascontiguousarray(row, np.float32) for row in rows] or [np.zeros((nodes.size, 3), np.float32)]


def _node_light(*arguments):
    """The light (n, 3) float32 at the nodes, every term of ``_node_terms`` summed, as steps."""
    return np.sum((yield from _node_terms(*arguments)), axis=0)


def _emitted(settings, source, emitters, engines, fraction):
    """The emitters' light (3, N) at ``source``'s elements, cast against every caster with
    ``settings.shadows``, as steps; zeros without emitters."""
    if emitters is None:
        return np.zeros((3, source.size), np.float32)
    blocking = engines.blocking([source]) if settings.shadows else None
    return (yield from passed_on(emitted_light_steps(source, emitters, blocking, settings.shadow_samples),
                                 lambda step: ("Emissive surfaces", fraction(step[0] / max(step[1], 1)))))


def _linking_warnings(lights, warnings):
    """Bounced light is lit by every light at every caster: light linking's receivers are not
    applied to it."""
    for light in lights:
        if light.receivers is not None:
            warnings.append(Message("Light '{name}': its light linking is not applied to the light that bounces",
                                    name=light.name))
