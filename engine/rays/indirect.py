# SPDX-License-Identifier: GPL-3.0-or-later
"""Light from the casters' surfaces: what emissive surfaces give (``kernels.emitters``), and
what bounces (``kernels.bounce``): rays from the baked elements that keep what they hit, the
light at those hits from the bake's own lights, world and emitters, and its bounces.  See
docs/design.md."""

import numpy as np

from ...kernels.bounce import HitCaster, gather_steps_all
from ...kernels.emitters import emitted_light_steps
from ...kernels.methods import build_kernel
from ...kernels.rays import passed_on
from ...kernels.shading import Shader
from ..errors import Message
from .visibility import occlusion, receivers_box, visibility_steps


def surface_light_steps(settings, sources, lights, scene_lights, world, engines, warnings):
    """Per source, the light (3, N) float32 its elements receive from the casters' surfaces
    (emitted, and with ``settings.bounces`` bounced; None when there is neither), as steps
    yielding ``(what, fraction done)``.  ``lights`` as prepared for the bake, ``scene_lights``
    as read; the bounces' light is the exact cosine's, whatever the bake's method."""
    engine = engines.surface_engine()
    emitters = engine.surfaces.emitters if engine is not None else None
    if engine is None or not (settings.bounces_light or emitters is not None):
        return None
    light = []
    for number, source in enumerate(sources):
        light.append((yield from _emitted(settings, source, emitters, engines,
                                          lambda done, number=number: (number + done) / len(sources) / 2)))
    if settings.bounces_light:
        _linking_warnings(lights, warnings)
        caster = HitCaster(engine.cast_faces, occlusion(engine, receivers_box(sources)).reach)
        gather = yield from passed_on(gather_steps_all(sources, caster, engine.surfaces, settings.bounces,
                                                       settings.world_samples),
                                      lambda step: ("Bounced light", 0.5 + 0.4 * step[0] / max(step[1], 1)))
        nodes = gather.nodes.source(np.arange(gather.nodes.size), sources[0].frame)
        (visible,) = yield from passed_on(visibility_steps(settings, lights, world, [nodes], engines),
                                          lambda step: ("Light where it bounces", 0.9 + 0.05 * step[1]))
        direct = Shader(build_kernel('REFERENCE'), scene_lights, threads=settings.threads).shade(
            nodes, factors=visible.factors, world=visible.world)[:, :3].T
        direct = direct + (yield from _emitted(settings, nodes, emitters, engines, lambda done: 0.95 + 0.05 * done))
        light = [own + brought for own, brought in zip(light, gather.light(np.ascontiguousarray(direct.T,
                                                                                                   np.float32)))]
    return light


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
