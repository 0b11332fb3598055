# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounced light: rays from the baked elements that keep what they hit, the light at those
hits from the bake's own lights and world, and its bounces (``kernels.bounce``).  See
docs/design.md."""

import numpy as np

from ...kernels.bounce import HitCaster, gather_steps_all
from ...kernels.methods import build_kernel
from ...kernels.rays import passed_on
from ...kernels.shading import Shader
from ..errors import Message
from .visibility import receivers_box, occlusion, visibility_steps


def gather_steps(settings, sources, engines):
    """The sources' ``kernels.bounce.Gather`` (what their rays and their hits' rays hit), as
    steps yielding ``(what, fraction of its rays done)``."""
    engine = engines.surface_engine()
    caster = HitCaster(engine.cast_faces, occlusion(engine, receivers_box(sources)).reach)
    return (yield from passed_on(gather_steps_all(sources, caster, engine.surfaces, settings.bounces,
                                                  settings.world_samples),
                                 lambda step: ("Bounced light", step[0] / max(step[1], 1))))


def bounced_steps(settings, gather, lights, scene_lights, world, engines, frame, threads):
    """Per source of ``gather``, its bounced light (3, N) float32, as steps: the light at the
    nodes its rays hit (``lights`` as prepared for the bake, ``scene_lights`` as read, and
    ``world``, cast by ``engines``; the exact cosine, whatever the bake's method), then its
    bounces."""
    nodes = gather.nodes.source(np.arange(gather.nodes.size), frame)
    (visible,) = yield from passed_on(visibility_steps(settings, lights, world, [nodes], engines),
                                      lambda step: ("Light at the bounces", step[1]))
    exact = Shader(build_kernel('REFERENCE'), scene_lights, threads=threads)
    direct = exact.shade(nodes, factors=visible.factors, world=visible.world)[:, :3]
    return gather.light(np.ascontiguousarray(direct, np.float32))


def linking_warnings(lights, warnings):
    """Bounced light is lit by every light at every caster: light linking's receivers are not
    applied to it."""
    for light in lights:
        if light.receivers is not None:
            warnings.append(Message("Light '{name}': its light linking is not applied to the light that bounces",
                                    name=light.name))
