# SPDX-License-Identifier: GPL-3.0-or-later
"""Shadows against Cycles: hard lights exactly, soft lights against converged Cycles; the
casters Cycles uses; nothing left behind by the ray engine; the same colours every time."""

import math

import bpy
import numpy as np
import pytest
from mathutils import Vector

from helpers import (add_light, analytic_point, cycles_bake, cycles_stage, live_session, read_colors, relight,
                     select_only, world_vertices)
from oracle import spread_value
from lambert_bake.engine import LIVE, BakeSettings, bake_steps
from lambert_bake.kernels.rays import finished
from lambert_bake.engine.rays import casters as ray_casters, raycast as ray_engine


@pytest.fixture
def stage(scene):
    """A floor grid, a cube standing over it, Cycles set up for baking; shadows on."""
    cycles_stage(scene)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=40, y_subdivisions=40, size=6.0)
    floor = bpy.context.active_object
    floor.name = "Floor"
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.3, -0.2, 1.2))
    cube = bpy.context.active_object
    cube.name = "Cube"
    select_only(floor)
    return floor, cube


def cycles(obj, lights, samples=1, domain='POINT'):
    """Cycles' red channel: the tests light in white."""
    return cycles_bake(obj, lights, samples, domain)[:, 0]


def ours(obj, **options):
    select_only(obj)
    assert bpy.ops.lambert_bake.bake(**options) == {'FINISHED'}
    return read_colors(obj.data, options.get('attribute_name', "LambertBake"))[:, 0].astype(np.float64)


def agreement(got, expected, unshadowed):
    """The share of the clearly lit elements (over 1 % of the brightest) on which both agree
    about being in light or in shadow, and the mean absolute error over the mean."""
    judged = unshadowed > 0.01 * unshadowed.max()
    lit_ours, lit_cycles = got > 0.5 * unshadowed, expected > 0.5 * unshadowed
    return (lit_ours == lit_cycles)[judged].mean(), np.abs(got - expected)[judged].mean() / expected[judged].mean()


@pytest.mark.parametrize('kind', ['POINT', 'SUN', 'SPOT'])
def test_hard_light_under_an_occluder_as_cycles(stage, kind):
    floor, cube = stage
    light = add_light(kind, location=(-0.5, 0.4, 4.0), target=(0.2, -0.1, 0.0), energy=300.0 if kind != 'SUN' else 3.0,
                      **({'spot_size': 1.2} if kind == 'SPOT' else {}))
    expected = cycles(floor, [light])
    got = ours(floor)
    unshadowed = ours(floor, shadows=False, attribute_name="Unshadowed")
    share, error = agreement(got, expected, unshadowed)
    assert share >= 0.99 and error <= 0.02, (share, error)
    shadowed = got == 0.0
    assert 0.03 < (shadowed & (unshadowed > 0)).mean() < 0.5           # the cube's shadow is there
    lit = got > 0.0
    np.testing.assert_allclose(got[lit], unshadowed[lit], rtol=1e-6)   # lit elements get the light exactly


def test_an_object_with_shadow_ray_visibility_off_casts_nothing(stage):
    floor, cube = stage
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    cube.visible_shadow = False
    got = ours(floor)
    positions, normals = world_vertices(floor)
    np.testing.assert_allclose(got, analytic_point(positions, normals, (0.0, 0.0, 4.0), 300.0)[:, 0], rtol=2e-5,
                               atol=1e-7)
    expected = cycles(floor, [light])
    assert agreement(got, expected, got)[0] >= 0.99


def test_an_instanced_caster_casts(stage):
    floor, cube = stage
    scene = bpy.context.scene
    blocks = bpy.data.collections.new("Blocks")
    scene.collection.children.link(blocks)
    scene.collection.objects.unlink(cube)
    blocks.objects.link(cube)
    bpy.context.view_layer.layer_collection.children["Blocks"].exclude = True
    instancer = bpy.data.objects.new("Instancer", None)
    instancer.instance_type, instancer.instance_collection = 'COLLECTION', blocks
    instancer.location = (-1.0, 0.5, 0.0)
    scene.collection.objects.link(instancer)
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    got = ours(floor)
    assert (got == 0.0).mean() > 0.03
    share, error = agreement(got, cycles(floor, [light]), ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)


def test_instances_of_different_collections_each_cast_their_own_shape(stage):
    floor, cube = stage
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.3, location=(0.0, 0.0, 0.0))
    ball = bpy.context.active_object
    for name, obj, location in (("Blocks", cube, (-1.2, 0.8, 0.0)), ("Balls", ball, (1.2, -0.8, 1.0))):
        collection = bpy.data.collections.new(name)
        scene.collection.children.link(collection)
        for owner in list(obj.users_collection):
            owner.objects.unlink(obj)
        collection.objects.link(obj)
        bpy.context.view_layer.layer_collection.children[name].exclude = True
        instancer = bpy.data.objects.new(f"{name} Instancer", None)
        instancer.instance_type, instancer.instance_collection = 'COLLECTION', collection
        instancer.location = location
        scene.collection.objects.link(instancer)
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    got = ours(floor)
    share, error = agreement(got, cycles(floor, [light]), ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)


@pytest.mark.parametrize('tree_triangles,slabs', [(ray_engine.TREE_TRIANGLES, 0), (1500, 6), (2500, 4)])
def test_a_large_caster_copied_by_blender_and_casters_in_several_meshes_shadow_as_cycles(stage, monkeypatch,
                                                                                          tree_triangles, slabs):
    floor, cube = stage
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=0.5, location=(-1.0, 0.6, 1.0),
                                         rotation=(0.3, 0.2, 0.5), scale=(1.0, 0.6, 0.8))
    light = add_light('POINT', location=(-0.5, 0.4, 4.0), energy=300.0)
    gathered = ours(floor)
    # The ball (1,986 vertices, 4,032 triangles) copied by Blender; the floor (1,681) and the
    # cube gathered apart (3,212 triangles); each cut into slabs, a ray tree each, when more
    # than ``tree_triangles`` in a bake of short steps.
    monkeypatch.setattr(ray_casters, 'GROUP', 1700)
    monkeypatch.setattr(ray_engine, 'TREE_TRIANGLES', tree_triangles)
    made = []
    slab_tree = ray_engine._slab_tree
    monkeypatch.setattr(ray_engine, '_slab_tree', lambda *arguments: made.append(1) or slab_tree(*arguments))
    select_only(floor)
    finished(bake_steps(bpy.context, BakeSettings(shadows=True, attribute_name="Short steps"), short_steps=True))
    got = read_colors(floor.data, "Short steps")[:, 0].astype(np.float64)
    assert len(made) == slabs
    share, error = agreement(got, cycles(floor, [light]), ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)
    assert np.mean(got == gathered) >= 0.999
    ball_shadow = (got == 0.0) & (world_vertices(floor)[0][:, 0] < -0.6)
    assert ball_shadow.mean() > 0.02


def test_shadows_are_the_same_every_bake_and_for_any_thread_count(stage):
    floor, cube = stage
    add_light('AREA', location=(0.0, 0.0, 3.0), energy=200.0, size=1.5)
    add_light('POINT', location=(1.0, 1.0, 3.0), energy=100.0, shadow_soft_size=0.4)
    first = ours(floor, threads=1)
    assert 0.0 < first.min() or (first == 0.0).mean() < 0.5
    np.testing.assert_array_equal(ours(floor, threads=1), first)
    np.testing.assert_array_equal(ours(floor, threads=2), first)


def temporary_datablocks():
    return {name: len(getattr(bpy.data, name)) for name in ('objects', 'meshes', 'node_groups', 'scenes')}


def test_the_ray_engine_leaves_nothing_behind_also_after_an_error_and_undo(stage, monkeypatch):
    floor, cube = stage
    add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    before = temporary_datablocks()
    bpy.ops.ed.undo_push(message="before")
    assert bpy.ops.lambert_bake.bake('EXEC_DEFAULT', True) == {'FINISHED'}
    assert temporary_datablocks() == before and not ray_engine.leftovers()

    def failing(*_):
        raise RuntimeError("the ray engine failed")
    monkeypatch.setattr(ray_engine.RayEngine, 'cast', failing)
    with pytest.raises(RuntimeError, match="the ray engine failed"):
        bpy.ops.lambert_bake.bake()
    assert temporary_datablocks() == before and not ray_engine.leftovers()
    bpy.ops.ed.undo()
    bpy.ops.ed.redo()
    assert temporary_datablocks() == before and not ray_engine.leftovers()


SOFT_LIGHTS = [
    ('AREA', dict(shape='SQUARE', size=1.0), 1.0), ('AREA', dict(shape='SQUARE', size=1.0), 8.0),
    ('AREA', dict(shape='RECTANGLE', size=1.5, size_y=0.5), 1.5), ('AREA', dict(shape='RECTANGLE', size=1.5, size_y=0.5), 10.0),
    ('AREA', dict(shape='DISK', size=1.2), 1.2), ('AREA', dict(shape='DISK', size=1.2), 9.0),
    ('AREA', dict(shape='ELLIPSE', size=1.6, size_y=0.6), 1.6), ('AREA', dict(shape='ELLIPSE', size=1.6, size_y=0.6), 12.0),
    ('POINT', dict(shadow_soft_size=0.5), 1.5), ('SPOT', dict(shadow_soft_size=0.4, spot_size=1.6, spot_blend=0.3), 2.0),
    ('SUN', dict(angle=0.3), None),
]


@pytest.mark.parametrize('shadows', [False, True])
@pytest.mark.parametrize('kind,shape,height', SOFT_LIGHTS)
def test_a_soft_light_against_converged_cycles(stage, kind, shape, height, shadows):
    """A light a size away and far: the median ratio to Cycles at 1024 samples within 2 %."""
    floor, cube = stage
    cube.location = (0.9, 0.4, 0.45)     # beside the light's foot: a penumbra across the floor
    cube.scale = (0.6, 0.6, 0.6)
    bpy.context.view_layer.update()
    scale = 1.0 if height is None else height * height
    light = add_light(kind, location=(0.0, 0.0, height or 5.0), target=(0.3, 0.2, 0.0),
                      energy=3.0 if kind == 'SUN' else 100.0 * scale, **shape)
    if not shadows:
        cube.hide_render = True
    expected = cycles(floor, [light], samples=1024)
    got = ours(floor, shadows=shadows, shadow_samples=64)
    judged = expected > 0.05 * expected.max()
    assert judged.mean() > 0.2
    ratio = got[judged] / expected[judged]
    assert abs(np.median(ratio) - 1.0) < 0.02, (np.median(ratio), np.percentile(np.abs(ratio - 1), 90))


# --- live relighting keeps each light's shadows ----------------------------------------

def box_shadowed(points, light, lower, upper):
    """Whether the segment from each point to ``light`` crosses the box (float64 slab test)."""
    towards = np.asarray(light, np.float64) - points
    with np.errstate(divide='ignore', invalid='ignore'):
        first, second = (lower - points) / towards, (upper - points) / towards
    near = np.nanmax(np.minimum(first, second), axis=1)
    far = np.nanmin(np.maximum(first, second), axis=1)
    return (near <= far) & (far > 0.0) & (near < 1.0)


def assert_shadowed_point_lights(floor, cube, lights):
    """The floor's live colours: each point light's exact Lambert term where the cube does not
    stand between; all but the vertices on a shadow's edge."""
    positions, normals = world_vertices(floor)
    corners = np.array([cube.matrix_world @ Vector(corner) for corner in cube.bound_box], np.float64)
    lower, upper = corners.min(axis=0), corners.max(axis=0)
    expected = 0.0
    for light in lights:
        lit = ~box_shadowed(positions, tuple(light.location), lower, upper)
        term = analytic_point(positions, normals, tuple(light.location), light.data.energy, tuple(light.data.color))
        expected = expected + term[:, 0] * lit
    got = read_colors(floor.data, "LambertBake")[:, 0]
    assert np.isclose(got, expected, rtol=1e-4, atol=1e-6).mean() > 0.99


@pytest.fixture
def live_stage(stage):
    floor, cube = stage
    lights = [add_light('POINT', "Left", location=(-1.1, 0.3, 4.0), energy=300.0),
              add_light('POINT', "Right", location=(1.3, -0.4, 3.5), energy=200.0)]
    with live_session(floor):
        yield floor, cube, lights


def test_live_relighting_casts_again_only_for_what_changed(live_stage):
    floor, cube, (left, right) = live_stage
    bpy.context.evaluated_depsgraph_get()
    casts = LIVE.visibility.casts
    assert_shadowed_point_lights(floor, cube, [left, right])
    left.location = (-0.4, 0.9, 3.0)          # one light moves: its rays only
    relight()
    assert LIVE.visibility.casts == casts + 1
    assert_shadowed_point_lights(floor, cube, [left, right])
    right.data.energy, right.data.color = 120.0, (1.0, 0.5, 0.2)   # power and colour: no ray
    relight()
    assert LIVE.visibility.casts == casts + 1
    assert_shadowed_point_lights(floor, cube, [left, right])
    cube.location.x -= 0.7                    # a caster moves: every light's rays
    relight()
    assert LIVE.visibility.casts == casts + 3
    assert_shadowed_point_lights(floor, cube, [left, right])
    bpy.context.evaluated_depsgraph_get()
    assert not LIVE.pending                   # the re-bake's own writes ask for nothing


def test_live_relighting_follows_a_casters_shadow_switch_and_an_excluded_collection(live_stage):
    floor, cube, lights = live_stage
    cube.visible_shadow = False
    relight()
    unshadowed = sum(analytic_point(*world_vertices(floor), tuple(light.location), light.data.energy)[:, 0]
                     for light in lights)
    np.testing.assert_allclose(read_colors(floor.data, "LambertBake")[:, 0], unshadowed, rtol=1e-4, atol=1e-6)
    cube.visible_shadow = True
    relight()
    assert_shadowed_point_lights(floor, cube, lights)
    blocks = bpy.data.collections.new("Blocks")
    bpy.context.scene.collection.children.link(blocks)
    blocks.objects.link(cube)
    bpy.context.scene.collection.objects.unlink(cube)
    relight()
    assert_shadowed_point_lights(floor, cube, lights)
    bpy.context.view_layer.layer_collection.children["Blocks"].exclude = True
    relight()
    np.testing.assert_allclose(read_colors(floor.data, "LambertBake")[:, 0], unshadowed, rtol=1e-4, atol=1e-6)


def test_live_relighting_follows_a_moving_instancer(live_stage):
    floor, cube, lights = live_stage
    blocks = bpy.data.collections.new("Blocks")
    bpy.context.scene.collection.children.link(blocks)
    blocks.objects.link(cube)
    bpy.context.scene.collection.objects.unlink(cube)
    bpy.context.view_layer.layer_collection.children["Blocks"].exclude = True
    instancer = bpy.data.objects.new("Instancer", None)
    instancer.instance_type, instancer.instance_collection = 'COLLECTION', blocks
    bpy.context.scene.collection.objects.link(instancer)
    relight()
    for shift in (0.6, -1.3):
        instancer.location.x += shift   # only the Empty is updated
        relight()
        live_colours = read_colors(floor.data, "LambertBake")[:, 0]
        fresh = ours(floor, attribute_name="Fresh")
        np.testing.assert_array_equal(live_colours, fresh)
        assert (fresh == 0.0).mean() > 0.01   # the instance's shadow is there


@pytest.mark.parametrize('animated', ['light', 'caster'])
def test_live_relighting_follows_a_frame_change(live_stage, animated):
    floor, cube, (left, right) = live_stage
    moving = left if animated == 'light' else cube
    scene = bpy.context.scene
    scene.frame_set(1)
    moving.keyframe_insert('location', frame=1)
    moving.location.x += 0.8
    moving.keyframe_insert('location', frame=10)
    scene.frame_set(1)
    relight()
    assert_shadowed_point_lights(floor, cube, [left, right])
    scene.frame_set(10)
    relight()
    assert_shadowed_point_lights(floor, cube, [left, right])


@pytest.mark.parametrize('spread_degrees', [90.0, 45.0, 15.0])
def test_an_area_light_with_a_spread_is_integrated_without_noise_as_cycles(stage, spread_degrees):
    """A spread is integrated over the light, not sampled: without shadows the bake is the
    float64 integral (to 0.5 % of its largest value), and Cycles' converged value."""
    floor, cube = stage
    cube.hide_render = True
    light = add_light('AREA', location=(0.0, 0.0, 1.5), target=(0.3, 0.2, 0.0), energy=225.0, shape='SQUARE',
                      size=1.5, spread=math.radians(spread_degrees))
    got = ours(floor, shadows=False)
    positions, normals = world_vertices(floor)
    exact = spread_value(light, positions, normals)
    assert np.abs(got - exact).max() < 0.005 * exact.max()
    expected = cycles(floor, [light], samples=1024)
    judged = expected > 0.05 * expected.max()
    ratio = got[judged] / expected[judged]
    assert abs(np.median(ratio) - 1.0) < 0.02, np.median(ratio)
    assert np.abs(got - expected)[judged].mean() < 0.02 * expected[judged].mean()
