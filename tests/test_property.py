# SPDX-License-Identifier: GPL-3.0-or-later
"""A property-based test: seeded random scenes, checked against the float64 oracle.

Meshes with parents, scales and positions across many orders of magnitude, every light type
with random parameters over Blender's own property ranges, every method and both domains.
Each bake must give the oracle's value within the honest float32 error, or be refused with
a message naming an object or light, for a reason the oracle confirms.  The seeds are fixed,
so a failure is reproducible; the scenes are small, so the test stays within seconds.
"""

import math

import bmesh
import bpy
import numpy as np
import pytest

from lambert_bake.engine import BakeError, BakeSettings, bake
from oracle import EPS32, FLOAT32_MAX, FLOAT32_TINY, bake_oracle, light_power, method_bound, world_elements
from helpers import read_colors

SCENES = 200
METHODS = [('REFERENCE', 2001, 'TRUNCATE'), ('SQRT_TABLE', 21, 'TRUNCATE'), ('SQRT_TABLE', 2001, 'NEAREST'),
           ('INTEGRATED', 21, 'NEAREST'), ('INTEGRATED', 201, 'TRUNCATE'), ('INTEGRATED', 2001, 'TRUNCATE'),
           ('FAST_RSQRT', 2001, 'TRUNCATE')]
LIMIT = float(np.float32(1e30))
HAS_EXPOSURE = 'exposure' in bpy.types.Light.bl_rna.properties


def random_mesh(rng, name):
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    shape = rng.integers(3)
    if shape == 0:
        bmesh.ops.create_uvsphere(bm, u_segments=int(rng.integers(6, 16)), v_segments=int(rng.integers(4, 10)),
                                  radius=1.0)
    elif shape == 1:
        bmesh.ops.create_cube(bm, size=2.0)
    else:
        bmesh.ops.create_grid(bm, x_segments=int(rng.integers(2, 8)), y_segments=int(rng.integers(2, 8)), size=1.0)
    bm.to_mesh(mesh)
    bm.free()
    if rng.random() < 0.5:
        mesh.shade_smooth()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def random_scene(seed):
    """Objects and lights of a random scene, around a random place, at a random scale."""
    rng = np.random.default_rng(seed)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scale = 10.0 ** rng.uniform(-30, 29)
    place = rng.normal(size=3) * (10.0 ** rng.uniform(-2, 7) * scale if rng.random() < 0.6 else 0.0)
    objects = []
    for number in range(int(rng.integers(1, 4))):
        obj = random_mesh(rng, f"Mesh{number}")
        obj.scale = tuple(scale * 10.0 ** rng.uniform(-1.5, 1.5, 3) * rng.choice([-1.0, 1.0], 3, p=[0.15, 0.85]))
        obj.rotation_euler = tuple(rng.uniform(-math.pi, math.pi, 3))
        obj.location = tuple(place + rng.normal(size=3) * 3.0 * scale)
        if objects and rng.random() < 0.4:   # a child keeps its world matrix
            parent = objects[int(rng.integers(len(objects)))]
            bpy.context.view_layer.update()
            world = obj.matrix_world.copy()
            obj.parent = parent
            obj.matrix_world = world
        objects.append(obj)
    lights = []
    for number in range(int(rng.integers(1, 5))):
        kind = rng.choice(['SUN', 'POINT', 'SPOT', 'AREA'])
        data = bpy.data.lights.new(f"{kind.title()}{number}", kind)
        if hasattr(data, 'shadow_soft_size'):
            data.shadow_soft_size = 0.0
        distance = scale * 10.0 ** (rng.uniform(-0.5, 1.5) if rng.random() < 0.85 else rng.uniform(4, 13))
        power = 10.0 ** rng.uniform(-3, 6) * (1.0 if kind == 'SUN' else distance ** 2)
        data.energy = min(power, 1e28) * (-1.0 if rng.random() < 0.1 else 1.0)
        data.color = tuple(rng.uniform(0.0, 1.0, 3))
        if HAS_EXPOSURE:   # now and then beyond the power limit
            data.exposure = rng.uniform(-10.0, 10.0) if rng.random() < 0.2 else rng.uniform(-3.0, 3.0)
        if kind == 'SPOT':
            data.spot_size = rng.uniform(math.radians(1.0), math.pi)
            data.spot_blend = rng.uniform(0.0, 1.0)
        if kind == 'AREA':
            data.size = scale * 10.0 ** rng.uniform(-3, 0)
        light = bpy.data.objects.new(data.name, data)
        bpy.context.scene.collection.objects.link(light)
        light.location = tuple(place + rng.normal(size=3) / math.sqrt(3.0) * distance)
        light.rotation_euler = tuple(rng.uniform(-math.pi, math.pi, 3))
        light.scale = tuple(10.0 ** rng.uniform(-2, 2, 3))
        lights.append(light)
    bpy.context.view_layer.update()
    method, size, rounding = METHODS[int(rng.integers(len(METHODS)))]
    domain = rng.choice(['POINT', 'CORNER'])
    return objects, lights, BakeSettings(method=method, table_size=size, rounding=rounding, domain=domain,
                                         shadows=False)


def justified(message, objects, lights, domain):
    """Whether the oracle confirms a reason float32 cannot bake this scene that the message
    gives, and the message names an object or light."""
    names = [obj.name for obj in objects] + [light.name for light in lights]
    if not any(f"'{name}'" in message for name in names):
        return False
    reasons = []
    positional = [light for light in lights if light.data.type != 'SUN']
    if any(np.abs(light_power(light)).max() > LIMIT for light in lights) or \
            any(np.abs(np.array(light.matrix_world.translation)).max() > LIMIT for light in positional):
        reasons.append("beyond 1e+30")
    elements = [world_elements(obj, domain)[0] for obj in objects]
    if not all(np.all(np.isfinite(positions)) for positions in elements):   # Blender's own matrices failed
        return any(reason in message for reason in reasons + ["not finite"])
    if max(np.abs(positions).max() for positions in elements) > LIMIT:
        reasons.append("beyond 1e+30")
    values = [bake_oracle(obj, lights, domain, baked=objects)[2].max() for obj in objects]
    if max(values) > FLOAT32_MAX / 4:
        reasons.append("float32 colour")
    extent = max(np.ptp(np.concatenate(elements), axis=0).max(), 1e-300)
    nearest = min((np.linalg.norm(positions - np.array(light.matrix_world.translation), axis=1).min()
                   for positions in elements for light in positional), default=np.inf)
    if nearest < 1e-17 * extent:
        reasons.append("closer to a vertex than float32")
    return any(reason in message for reason in reasons)


@pytest.mark.parametrize('seed', range(SCENES))
def test_random_scene_against_the_oracle(scene, seed):
    objects, lights, settings = random_scene(seed)
    try:
        bake(bpy.context, settings, objects)
    except BakeError as error:
        assert justified(str(error), objects, lights, settings.domain), str(error)
        return
    bound_factor = method_bound(settings.method, settings.table_size, settings.rounding) * 1.01
    for obj in objects:
        expected, slack, magnitude = bake_oracle(obj, lights, settings.domain, baked=objects)
        got = read_colors(obj.data, settings.attribute_name)[:, :3].astype(np.float64)
        assert np.all(np.isfinite(got)), obj.name
        bound = slack + (bound_factor + 8 * EPS32) * magnitude + 8 * FLOAT32_TINY
        excess = (np.abs(got - expected) - bound) / np.maximum(bound, FLOAT32_TINY)
        worst = int(np.argmax(excess.max(axis=1)))
        assert excess.max() <= 0.0, (obj.name, settings, worst, got[worst], expected[worst], bound[worst])
