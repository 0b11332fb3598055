# SPDX-License-Identifier: GPL-3.0-or-later
"""Cycles as an independent oracle: its DIFFUSE bake with the DIRECT pass into a color attribute.

On an unshadowed convex mesh (a smooth UV sphere) with the world removed (it is a light
to Cycles), the REFERENCE bake must match Cycles within 1 % (median of the ratios) and
3 % (95th percentile of |ratio - 1|).  Cycles samples one light per sample, so a
scene with two lights is compared with the sum of two one-light Cycles bakes.
"""

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, cycles_bake, read_colors, select_only

MEDIAN_TOLERANCE = 0.01
P95_TOLERANCE = 0.03


@pytest.fixture
def sphere(scene):
    scene.world = None
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 4
    obj = add_sphere(segments=48, rings=24)
    select_only(obj)
    return obj


def assert_matches_cycles(obj, lights, hard=True):
    expected = cycles_bake(obj, lights)
    bpy.ops.lambert_bake.bake(method='REFERENCE')
    got = read_colors(obj.data, "LambertBake")[:, :3]
    # Compare where Cycles sees clearly lit vertices: at grazing angles the polygonal
    # sphere shadows itself, which a Lambert bake without shadows does not model.
    lit = expected > 0.2 * expected.max()
    assert lit.sum() > 100
    ratio = got[lit] / expected[lit]
    assert abs(np.median(ratio) - 1.0) < MEDIAN_TOLERANCE, np.median(ratio)
    assert np.percentile(np.abs(ratio - 1.0), 95) < P95_TOLERANCE, np.percentile(np.abs(ratio - 1.0), 95)
    # Where Cycles gives no light at all, so does the bake (the unlit hemisphere); a soft
    # light reaches a little past the terminator, where Cycles' few samples may miss it.
    if hard:
        dark = expected.max(axis=1) == 0.0
        assert np.all(got[dark] == 0.0)


def test_sun(sphere):
    assert_matches_cycles(sphere, [add_light('SUN', target=(-0.3, 0.5, -1.0), energy=3.0, color=(1.0, 0.8, 0.6))])


def test_point_light_of_radius_zero(sphere):
    assert_matches_cycles(sphere, [add_light('POINT', location=(2.0, -3.0, 2.5), energy=500.0)])


def test_spot_light_with_its_cone_edge_on_the_sphere(sphere):
    spot = add_light('SPOT', location=(0.0, -1.0, 5.0), target=(0.0, 0.0, 0.0), energy=800.0,
                     spot_size=0.35, spot_blend=0.5, color=(0.2, 0.6, 1.0))
    assert_matches_cycles(sphere, [spot])
    # The cone edge crosses the sphere: some lit-side vertices are outside it.
    facing = np.array([v.normal.z > 0.5 for v in sphere.data.vertices])
    assert np.any(read_colors(sphere.data, "LambertBake")[facing, 2] == 0.0)


def test_two_lights_at_once(sphere):
    lights = [add_light('POINT', location=(3.0, 0.0, 1.0), energy=400.0, color=(1.0, 0.2, 0.2)),
              add_light('SUN', target=(0.5, 0.5, -1.0), energy=2.0, color=(0.2, 0.2, 1.0))]
    assert_matches_cycles(sphere, lights)


def test_area_light_far_away_as_a_point(sphere):
    """The documented approximation holds for a small area light far from the mesh."""
    assert_matches_cycles(sphere, [add_light('AREA', location=(4.0, 4.0, 6.0), target=(0.0, 0.0, 0.0),
                                             energy=2000.0, size=0.05)])


def test_exposure_temperature_and_normalize(sphere):
    if 'exposure' not in bpy.types.Light.bl_rna.properties:
        pytest.skip("this Blender has no light exposure, temperature or normalize")
    light = add_light('POINT', location=(-2.0, 3.0, 2.0), energy=100.0, shadow_soft_size=0.2)
    light.data.exposure = 1.5
    light.data.use_temperature = True
    light.data.temperature = 3500.0
    light.data.normalize = False
    assert_matches_cycles(sphere, [light], hard=False)


def test_an_instanced_light(sphere):
    """Cycles lights the sphere with a light that only a collection instance brings."""
    scene = bpy.context.scene
    lamps = bpy.data.collections.new("Lamps")
    scene.collection.children.link(lamps)
    lamp = add_light('POINT', "Lamp", location=(0.0, 0.0, 2.0), energy=400.0, color=(1.0, 0.7, 0.4))
    scene.collection.objects.unlink(lamp)
    lamps.objects.link(lamp)
    bpy.context.view_layer.layer_collection.children["Lamps"].exclude = True
    instancer = bpy.data.objects.new("Instancer", None)
    instancer.instance_type, instancer.instance_collection = 'COLLECTION', lamps
    instancer.location = (1.5, -2.0, 0.5)
    scene.collection.objects.link(instancer)
    assert_matches_cycles(sphere, [instancer])


def test_a_light_of_negative_power_subtracts_as_in_cycles(sphere):
    lights = [add_light('POINT', "Bright", location=(2.5, -1.0, 2.0), energy=600.0),
              add_light('POINT', "Dark", location=(1.5, 1.5, 2.5), energy=-250.0)]
    expected = cycles_bake(sphere, lights)
    assert expected.min() < 0.0
    bpy.ops.lambert_bake.bake(method='REFERENCE')
    got = read_colors(sphere.data, "LambertBake")[:, :3]
    strong = np.abs(expected) > 0.2 * np.abs(expected).max()
    ratio = got[strong] / expected[strong]
    assert abs(np.median(ratio) - 1.0) < MEDIAN_TOLERANCE, np.median(ratio)


@pytest.mark.parametrize('shading', ['FLAT', 'SHARP_EDGES'])
def test_a_vertex_is_lit_as_the_mean_of_its_face_corners_as_in_cycles(scene, shading):
    """Cycles bakes a vertex as the mean of its face corners, each lit by its own normal: at
    a flat-shaded (or sharp-edged) cube's corner, the mean of three faces' cosines, where a
    vertex's averaged normal gives up to 1.73 times that, and light on a face that does not
    face the vertex's normal."""
    scene.world = None
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = bpy.context.active_object
    if shading == 'SHARP_EDGES':   # smooth faces split by sharp edges: its corners are its faces'
        cube.data.shade_smooth()
        cube.data.attributes.new('sharp_edge', 'BOOLEAN', 'EDGE').data.foreach_set('value', [True] * 12)
    sun = add_light('SUN', target=(-0.2, -0.3, -1.0), energy=3.0)
    lamp = add_light('POINT', location=(-3.0, 2.0, -2.5), energy=900.0)
    expected = cycles_bake(cube, [sun, lamp], 4)
    select_only(cube)
    bpy.ops.lambert_bake.bake(method='REFERENCE')
    got = read_colors(cube.data, "LambertBake")[:, :3]
    # The closed form: each vertex's three faces' light, by their normals, averaged.
    positions = np.array([tuple(vertex.co) for vertex in cube.data.vertices])
    to_sun = np.array(sun.matrix_world.to_3x3().col[2])
    closed = np.zeros(len(positions))
    for polygon in cube.data.polygons:
        normal = np.array(polygon.normal)
        for index in polygon.vertices:
            towards = np.array(lamp.location) - positions[index]
            distance = np.linalg.norm(towards)
            closed[index] += (3.0 * max(normal @ to_sun, 0.0) / np.pi
                              + 900.0 * max(normal @ towards / distance, 0.0) / (4.0 * np.pi ** 2 * distance ** 2)) / 3.0
    np.testing.assert_allclose(expected[:, 0], closed, rtol=0.01, atol=1e-4)
    np.testing.assert_allclose(got[:, 0], closed, rtol=1e-4, atol=1e-6)
