# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake operator on Blender data, against analytic values computed with mathutils."""

import itertools

import bpy
import numpy as np
import pytest

from helpers import (add_light, add_sphere, analytic_point, analytic_sun, cycles_vertices, read_colors, select_only,
                     world_vertices)
from lambert_bake.engine import BakeSettings, Job, bake, bake_steps


def test_sun_bake_matches_analytic(scene):
    sphere = add_sphere()
    sun = add_light('SUN', target=(0.3, -0.5, -1.0), energy=3.0, color=(1.0, 0.5, 0.25))
    select_only(sphere)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    colors = read_colors(sphere.data, "LambertBake")
    direction = np.array(sun.matrix_world.to_3x3().col[2])
    expected = cycles_vertices(sphere, lambda _, normals, faces: analytic_sun(normals, direction, 3.0, (1.0, 0.5, 0.25),
                                                                              faces))
    np.testing.assert_allclose(colors[:, :3], expected, atol=2e-6)
    np.testing.assert_array_equal(colors[:, 3], 1.0)


def test_world_space_with_rotation_and_non_uniform_scale(scene):
    sphere = add_sphere(location=(0.5, -1.0, 0.25))
    sphere.rotation_euler = (0.4, 0.2, 1.1)
    sphere.scale = (2.0, 0.5, 1.0)
    add_light('POINT', location=(4.0, 3.0, 2.0), energy=800.0)
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    expected = cycles_vertices(sphere, lambda positions, normals, faces: analytic_point(
        positions, normals, (4.0, 3.0, 2.0), 800.0, faces=faces))
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected, rtol=2e-5, atol=1e-6)


def test_corner_domain_shows_sharp_edges(scene):
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.active_object
    add_light('POINT', location=(3.0, 2.0, 4.0), energy=500.0)
    bpy.ops.lambert_bake.bake(domain='CORNER', attribute_name="Corners")
    bpy.ops.lambert_bake.bake(domain='POINT', attribute_name="Smooth")
    corners = read_colors(cube.data, "Corners")
    assert len(corners) == len(cube.data.loops) == 24
    positions, normals = world_vertices(cube, 'CORNER')
    np.testing.assert_allclose(corners[:, :3], analytic_point(positions, normals, (3.0, 2.0, 4.0), 500.0),
                               rtol=2e-5, atol=1e-7)
    # The corners of the vertex facing the light differ (three faces meet there).
    facing = next(v.index for v in cube.data.vertices if tuple(v.co) == (1.0, 1.0, 1.0))
    corners_of_facing = [loop.index for loop in cube.data.loops if loop.vertex_index == facing]
    assert len(set(corners[corners_of_facing, 0].round(6))) == 3
    assert len(read_colors(cube.data, "Smooth")) == 8


def test_byte_color_is_srgb_and_clamped(scene):
    sphere = add_sphere()
    add_light('SUN', target=(0.0, 0.0, -1.0), energy=10.0)   # up to 10/pi: above 1 on top
    select_only(sphere)
    bpy.ops.lambert_bake.bake(color_type='BYTE_COLOR')
    bpy.ops.lambert_bake.bake(color_type='FLOAT_COLOR', attribute_name="Float")
    attribute = sphere.data.color_attributes["LambertBake"]
    assert attribute.data_type == 'BYTE_COLOR'
    linear = read_colors(sphere.data, "Float")[:, :3]
    srgb = np.empty(len(attribute.data) * 4, np.float32)
    attribute.data.foreach_get('color_srgb', srgb)
    srgb = srgb.reshape(-1, 4)[:, :3]
    clamped = np.clip(linear, 0.0, 1.0)
    expected = np.where(clamped <= 0.0031308, clamped * 12.92, 1.055 * clamped ** (1 / 2.4) - 0.055)
    assert linear.max() > 3.0 and srgb.max() == 1.0
    np.testing.assert_allclose(srgb, expected, atol=0.6 / 255)


def test_attribute_is_active_and_renders(scene):
    sphere = add_sphere()
    sphere.data.color_attributes.new("Paint", 'FLOAT_COLOR', 'POINT')
    add_light('SUN')
    select_only(sphere)
    bpy.ops.lambert_bake.bake(attribute_name="Lit")
    colors = sphere.data.color_attributes
    assert colors.active_color_name == "Lit"
    assert colors.default_color_name == "Lit"
    assert colors.render_color_index == list(colors).index(colors["Lit"])


def test_rebake_reuses_the_attribute(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(0.0, 0.0, 3.0), energy=100.0)
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    first = read_colors(sphere.data, "LambertBake")
    light.data.energy = 200.0
    bpy.ops.lambert_bake.bake()
    assert len(sphere.data.color_attributes) == 1
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], 2.0 * first[:, :3], rtol=1e-6)


def test_evaluated_mesh_follows_shape_keys_and_modifiers(scene):
    sphere = add_sphere()
    sphere.shape_key_add(name="Basis")
    key = sphere.shape_key_add(name="Shifted")
    for point in key.data:
        point.co.z += 2.0
    key.value = 1.0
    modifier = sphere.modifiers.new("Displace", 'DISPLACE')
    modifier.strength = 0.25
    add_light('POINT', location=(0.0, 0.0, 6.0), energy=300.0)
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    positions, normals = world_vertices(sphere)
    assert positions[:, 2].min() > 0.5          # the evaluated, shifted and displaced sphere
    expected = analytic_point(positions, normals, (0.0, 0.0, 6.0), 300.0)
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected, rtol=2e-5, atol=1e-7)


def test_the_lights_are_those_a_render_uses(scene):
    """Viewport-hidden lights light the bake, as they light a Cycles render; a light disabled
    for renders, or in a collection disabled for renders or excluded, does not."""
    a = add_sphere("A", location=(-3.0, 0.0, 0.0))
    b = add_sphere("B", location=(3.0, 0.0, 0.0))
    add_light('POINT', "Visible", location=(0.0, 0.0, 4.0), energy=400.0)
    add_light('POINT', "HiddenInViewport", location=(0.0, 4.0, 0.0), energy=300.0).hide_set(True)
    add_light('POINT', "DisabledInViewports", location=(0.0, -4.0, 1.0), energy=200.0).hide_viewport = True
    add_light('POINT', "NotRendered", location=(0.0, -4.0, 0.0), energy=400.0).hide_render = True
    for name, flag in (("Excluded", 'exclude'), ("NotRenderedCollection", 'hide_render')):
        collection = bpy.data.collections.new(name)
        scene.collection.children.link(collection)
        light = add_light('SUN', f"In{name}", energy=5.0)
        scene.collection.objects.unlink(light)
        collection.objects.link(light)
        if flag == 'exclude':
            bpy.context.view_layer.layer_collection.children[name].exclude = True
        else:
            collection.hide_render = True
    select_only(a, b)
    result = bake(bpy.context, BakeSettings(shadows=False))
    assert result.lights == 3 and sorted(result.objects) == ["A", "B"]
    assert result.elements == len(a.data.vertices) + len(b.data.vertices)
    for obj in (a, b):
        expected = cycles_vertices(obj, lambda positions, normals, faces: sum(
            analytic_point(positions, normals, location, energy, faces=faces) for location, energy in
            (((0.0, 0.0, 4.0), 400.0), ((0.0, 4.0, 0.0), 300.0), ((0.0, -4.0, 1.0), 200.0))))
        np.testing.assert_allclose(read_colors(obj.data, "LambertBake")[:, :3], expected, rtol=2e-5, atol=1e-7)


def test_lights_that_collection_instances_bring(scene):
    """A collection of lights, excluded from the view layer and instanced twice by empties."""
    sphere = add_sphere()
    lamps = bpy.data.collections.new("Lamps")
    scene.collection.children.link(lamps)
    lamp = add_light('POINT', "Lamp", location=(0.0, 0.0, 3.0), energy=250.0)
    scene.collection.objects.unlink(lamp)
    lamps.objects.link(lamp)
    bpy.context.view_layer.layer_collection.children["Lamps"].exclude = True
    for name, offset in (("Left", (-2.0, 0.0, 0.0)), ("Right", (2.0, 1.0, 0.5))):
        instancer = bpy.data.objects.new(name, None)
        instancer.instance_type, instancer.instance_collection = 'COLLECTION', lamps
        instancer.location = offset
        scene.collection.objects.link(instancer)
    select_only(sphere)
    result = bake(bpy.context, BakeSettings(shadows=False))
    assert result.lights == 2
    expected = cycles_vertices(sphere, lambda positions, normals, faces: analytic_point(
        positions, normals, (-2.0, 0.0, 3.0), 250.0, faces=faces) + analytic_point(
        positions, normals, (2.0, 1.0, 3.5), 250.0, faces=faces))
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected, rtol=2e-5, atol=1e-7)
    bpy.data.objects["Right"].hide_render = True
    assert bake(bpy.context, BakeSettings(shadows=False)).lights == 1


@pytest.mark.parametrize('method,size', [('REFERENCE', 2001), ('SQRT_TABLE', 21), ('INTEGRATED', 201)])
def test_every_method_through_the_operator(scene, method, size):
    sphere = add_sphere()
    add_light('POINT', location=(2.0, 2.0, 2.0), energy=300.0)
    select_only(sphere)
    bpy.ops.lambert_bake.bake(method=method, table_size=size, intensity=2.0, ambient=(0.1, 0.2, 0.3))
    expected = 2.0 * cycles_vertices(sphere, lambda positions, normals, faces: analytic_point(
        positions, normals, (2.0, 2.0, 2.0), 300.0, faces=faces)) + (0.1, 0.2, 0.3)
    tolerance = {'REFERENCE': 1e-5, 'SQRT_TABLE': 0.12, 'INTEGRATED': 0.006}[method]
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected, rtol=tolerance, atol=1e-6)


def test_report_gives_count_and_milliseconds(scene, capfd):
    sphere = add_sphere()
    add_light('SUN')
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    out = capfd.readouterr().out
    assert f"Baked {len(sphere.data.vertices):,} vertices on 1 object(s) from 1 light(s) with REFERENCE in" in out
    assert " ms" in out


@pytest.mark.parametrize('shadows,stages', [
    (False, ["Reading the scene", "Shading", "Writing"]),
    (True, ["Reading the scene", "Finding where rays start", "Building the ray tree", "Shadows of 'Sun'", "Shading",
            "Writing"])])
def test_progress_is_reported_per_stage(scene, shadows, stages):
    objects = [add_sphere(f"S{i}", location=(3.0 * i, 0.0, 0.0)) for i in range(3)]
    add_light('SUN')
    select_only(*objects)
    job = Job(bake_steps(bpy.context, BakeSettings(shadows=shadows)))
    statuses = []
    while job.step():
        statuses.append(job.status)
    assert [what for what, _ in itertools.groupby(what for what, _ in statuses)] == stages
    assert [fraction for _, fraction in statuses] == sorted(fraction for _, fraction in statuses)
    assert sorted(job.result.objects) == ["S0", "S1", "S2"]


def test_lights_in_blender_units(scene):
    """Exposure, temperature and normalize change the power as Cycles does (Blender 5.x)."""
    light_data = bpy.types.PointLight.bl_rna.properties
    if 'exposure' not in light_data:
        pytest.skip("this Blender has no light exposure, temperature or normalize")
    sphere = add_sphere()
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=100.0)
    select_only(sphere)
    bpy.ops.lambert_bake.bake(attribute_name="Plain")
    light.data.exposure = 1.5
    light.data.use_temperature = True
    light.data.temperature = 3000.0
    light.data.normalize = False
    bpy.ops.lambert_bake.bake(attribute_name="Tuned")
    plain = read_colors(sphere.data, "Plain")[:, :3]
    tuned = read_colors(sphere.data, "Tuned")[:, :3]
    lit = plain[:, 0] > 1e-3
    factor = 2.0 ** 1.5 * 4.0 * np.array(light.data.temperature_color)   # radius 0: Cycles' area is 4
    np.testing.assert_allclose(tuned[lit] / plain[lit], np.broadcast_to(factor, tuned[lit].shape), rtol=1e-5)


def test_thread_count_does_not_change_the_bake(scene):
    spheres = [add_sphere(f"S{i}", location=(2.5 * i, 0.0, 0.0), segments=64, rings=32) for i in range(3)]
    add_light('POINT', location=(0.0, -3.0, 3.0), energy=300.0)
    add_light('SPOT', location=(2.0, 2.0, 4.0), target=(2.5, 0.0, 0.0), energy=500.0, spot_size=1.0)
    select_only(*spheres)
    bpy.ops.lambert_bake.bake(threads=1, attribute_name="One")
    bpy.ops.lambert_bake.bake(threads=2, attribute_name="Two")
    bpy.ops.lambert_bake.bake(threads=0, attribute_name="All")
    for sphere in spheres:
        one = read_colors(sphere.data, "One")
        np.testing.assert_array_equal(read_colors(sphere.data, "Two"), one)
        np.testing.assert_array_equal(read_colors(sphere.data, "All"), one)
