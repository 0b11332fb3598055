# SPDX-License-Identifier: GPL-3.0-or-later
"""What a render shows is what casts and lights, against Cycles: instances at any depth (nested
collections, Geometry Nodes, vertices and faces, point clouds), render switches and levels,
objects disabled in viewports, a far object or a bad caster elsewhere in the scene, and the
lights' own switches (Cast Shadow, Diffuse visibility, node trees, portals)."""

import math

import bpy
import numpy as np
import pytest

from helpers import add_light, cycles_bake, geometry_nodes, read_colors, select_only
from test_shadows import agreement, cycles, ours, stage  # noqa: F401  (stage is a fixture)


def assert_as_cycles(floor, lights, share=0.99, error=0.02, judged=None):
    """The floor's bake against Cycles' at 1 sample (hard lights are exact there): the share
    of elements both find lit or shadowed, and the mean error, over ``judged`` (default all)."""
    got = ours(floor)
    expected = cycles(floor, lights)
    unshadowed = ours(floor, shadows=False, attribute_name="Unshadowed")
    if judged is not None:
        got, expected, unshadowed = got[judged], expected[judged], unshadowed[judged]
    found = agreement(got, expected, unshadowed)
    assert found[0] >= share and found[1] <= error, found
    return got, expected, unshadowed


def shadowed_share(floor):
    """The share of the floor's elements that the bake finds in full shadow."""
    return float((read_colors(floor.data, "LambertBake")[:, 0] == 0.0).mean())


def exclude_into_collection(scene, name, *objects):
    """A new collection of ``objects`` (moved out of theirs), excluded from the view layer."""
    collection = bpy.data.collections.new(name)
    scene.collection.children.link(collection)
    for obj in objects:
        for owner in list(obj.users_collection):
            owner.objects.unlink(obj)
        collection.objects.link(obj)
    bpy.context.view_layer.layer_collection.children[name].exclude = True
    return collection


def instancer(scene, name, collection, location, parent_collection=None):
    empty = bpy.data.objects.new(name, None)
    empty.instance_type, empty.instance_collection = 'COLLECTION', collection
    empty.location = location
    (parent_collection or scene.collection).objects.link(empty)
    return empty


# --- instances -----------------------------------------------------------------------------

def test_a_nested_collection_instance_casts(stage):
    floor, cube = stage
    scene = bpy.context.scene
    inner = exclude_into_collection(scene, "Inner", cube)
    outer = bpy.data.collections.new("Outer")
    scene.collection.children.link(outer)
    instancer(scene, "Inner Instancer", inner, (-0.8, 0.4, 0.0), outer)
    bpy.context.view_layer.layer_collection.children["Outer"].exclude = True
    instancer(scene, "Outer Instancer", outer, (0.2, 0.1, 0.3))
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    assert_as_cycles(floor, [light])
    assert shadowed_share(floor) > 0.03


def instance_on_points(obj, instance):
    """Geometry Nodes on ``obj``: ``instance`` (an object) on its points, and nothing else."""
    def build(tree, group_in, group_out):
        on_points = tree.nodes.new('GeometryNodeInstanceOnPoints')
        info = tree.nodes.new('GeometryNodeObjectInfo')
        info.inputs['Object'].default_value = instance
        tree.links.new(group_in.outputs[0], on_points.inputs['Points'])
        tree.links.new(info.outputs['Geometry'], on_points.inputs['Instance'])
        tree.links.new(on_points.outputs['Instances'], group_out.inputs[0])
    geometry_nodes(obj, build)


def points_mesh(name, points, location=(0.0, 0.0, 0.0)):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(points, [], [])
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    return obj


def test_geometry_nodes_instances_cast_their_own_shape(stage):
    floor, cube = stage
    cube.scale = (0.5, 0.5, 0.5)
    exclude_into_collection(bpy.context.scene, "Hidden", cube)
    instance_on_points(points_mesh("Scatter", [(-1.2, 0.8, 1.0), (1.0, -0.9, 0.8), (0.2, 1.4, 1.3)]), cube)
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    assert_as_cycles(floor, [light])
    assert shadowed_share(floor) > 0.02


@pytest.mark.parametrize('kind', ['VERTS', 'FACES'])
def test_vertex_and_face_instances_cast(stage, kind):
    floor, cube = stage
    cube.scale = (0.3, 0.3, 0.3)
    if kind == 'VERTS':
        parent = points_mesh("Parent", [(-1.2, 0.8, 1.0), (1.0, -0.9, 0.8), (0.2, 1.4, 1.3)])
    else:   # four faces, four instances
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=3, y_subdivisions=3, size=2.4, location=(0.0, 0.0, 1.2))
        parent = bpy.context.active_object
    cube.parent = parent
    parent.instance_type = kind
    light = add_light('POINT', location=(0.33, 0.21, 4.0), energy=300.0)   # no shadow's edge on a row of vertices
    assert_as_cycles(floor, [light])
    assert shadowed_share(floor) > 0.005


def test_a_point_cloud_casts_its_points_as_spheres(stage):
    floor, cube = stage
    cube.hide_render = True
    cloud = points_mesh("Cloud", [(-1.0, 0.6, 1.0), (0.8, -0.7, 0.8), (0.3, 1.2, 1.4), (-0.4, -1.1, 0.6)])

    def build(tree, group_in, group_out):
        to_points = tree.nodes.new('GeometryNodeMeshToPoints')
        to_points.inputs['Radius'].default_value = 0.35
        tree.links.new(group_in.outputs[0], to_points.inputs['Mesh'])
        tree.links.new(to_points.outputs['Points'], group_out.inputs[0])
    geometry_nodes(cloud, build)
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    # The spheres' outlines: an icosphere's edge is a few percent of a radius from the sphere's.
    assert_as_cycles(floor, [light], share=0.985, error=0.04)
    assert shadowed_share(floor) > 0.02


# --- render, not viewport ----------------------------------------------------------------

def test_a_render_only_modifier_casts_and_a_viewport_only_one_does_not(stage):
    floor, cube = stage
    cube.scale = (0.4, 0.4, 0.4)
    render_only = cube.modifiers.new("Render Array", 'ARRAY')
    render_only.relative_offset_displace = (3.0, 0.0, 0.0)
    render_only.show_viewport = False
    viewport_only = cube.modifiers.new("Viewport Array", 'ARRAY')
    viewport_only.relative_offset_displace = (0.0, 3.0, 0.0)
    viewport_only.show_render = False
    cube.location = (-1.4, -0.6, 1.0)
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    assert_as_cycles(floor, [light])


def test_subdivision_casts_at_its_render_level(stage):
    floor, cube = stage
    cube.scale = (0.8, 0.8, 0.8)
    subdivision = cube.modifiers.new("Subdivision", 'SUBSURF')
    subdivision.levels, subdivision.render_levels = 0, 3
    light = add_light('POINT', location=(-0.6, 0.5, 4.0), energy=300.0)
    assert_as_cycles(floor, [light], share=0.995)


def test_an_object_disabled_in_viewports_casts_where_the_render_puts_it(stage):
    floor, cube = stage
    parent = bpy.data.objects.new("Carrier", None)
    bpy.context.scene.collection.objects.link(parent)
    cube.parent = parent
    cube.hide_viewport = True
    bpy.context.view_layer.update()
    parent.location = (-1.3, 0.9, 0.2)   # the viewport no longer evaluates the cube
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    assert_as_cycles(floor, [light])


def test_a_parented_light_disabled_in_viewports_lights_from_where_the_render_puts_it(stage):
    floor, cube = stage
    carrier = bpy.data.objects.new("Carrier", None)
    bpy.context.scene.collection.objects.link(carrier)
    light = add_light('SPOT', location=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0), energy=300.0, spot_size=1.0)
    light.parent = carrier
    light.hide_viewport = True
    bpy.context.view_layer.update()
    carrier.location = (1.5, -1.0, 0.0)   # the viewport no longer evaluates the light
    expected = cycles(floor, [light])
    got = ours(floor)
    unshadowed = ours(floor, shadows=False, attribute_name="Unshadowed")
    share, error = agreement(got, expected, unshadowed)
    assert share >= 0.99 and error <= 0.02, (share, error)


# --- far and bad casters elsewhere ------------------------------------------------------------

@pytest.mark.parametrize('elsewhere', ['a ground of 2,000 km', 'a cube 1,000 km away'])
def test_a_contact_shadow_stays_whatever_else_is_in_the_scene(stage, elsewhere):
    """A block 2 cm over the floor, lit from the side: the floor's shadow at its foot."""
    floor, cube = stage
    cube.location, cube.scale = (0.2, -0.3, 0.52), (1.0, 1.0, 1.0)
    if elsewhere.startswith('a ground'):
        bpy.ops.mesh.primitive_plane_add(size=2.0e6, location=(0.0, 0.0, -5.0))
    else:
        bpy.ops.mesh.primitive_cube_add(size=10.0, location=(1.0e6, 3.0e5, 0.0))
    light = add_light('POINT', location=(-3.0, 2.0, 3.0), energy=900.0)
    positions = np.array([vertex.co[:] for vertex in floor.data.vertices]) @ np.array(floor.matrix_world)[:3, :3].T
    near = np.abs(positions[:, :2] - (0.2, -0.3)).max(axis=1) < 1.2   # the block's foot and its shadow
    got, expected, _ = assert_as_cycles(floor, [light], judged=near)
    assert (expected == 0.0).mean() > 0.2   # Cycles' shadow is there to be kept


@pytest.mark.parametrize('flaw', ['not finite', 'beyond 1e30'])
def test_a_bad_caster_is_skipped_with_a_warning_and_every_other_shadow_stays(stage, flaw, capfd):
    floor, cube = stage
    bpy.ops.mesh.primitive_ico_sphere_add(radius=0.3, location=(2.2, 2.2, 1.0))
    bad = bpy.context.active_object
    bad.name = "Broken"
    bad.data.vertices[0].co = (math.nan, 0.0, 0.0) if flaw == 'not finite' else (1e35, 0.0, 0.0)
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    select_only(floor)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    assert "Object 'Broken':" in capfd.readouterr().out
    bad.hide_render = True   # Cycles' reference without it: what its good triangles shadow is off the floor
    got = read_colors(floor.data, "LambertBake")[:, 0].astype(np.float64)
    expected = cycles(floor, [light])
    share, error = agreement(got, expected, ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)
    assert (got == 0.0).mean() > 0.03


# --- the lights' own switches -----------------------------------------------------------------

def test_a_light_that_casts_no_shadow_lights_through_everything(stage):
    floor, cube = stage
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    light.data.use_shadow = False
    got, expected, unshadowed = assert_as_cycles(floor, [light])
    np.testing.assert_array_equal(got, unshadowed)


def test_a_light_invisible_to_diffuse_rays_gives_no_light(stage):
    floor, cube = stage
    key = add_light('POINT', "Key", location=(0.0, 0.0, 4.0), energy=300.0)
    hidden = add_light('POINT', "Glossy Only", location=(1.0, 1.0, 3.0), energy=500.0)
    hidden.visible_diffuse = False
    expected = cycles_bake(floor, [key, hidden], 1)[:, 0]
    got = ours(floor)
    share, error = agreement(got, expected, ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)


def light_nodes(light, build):
    """The light's node tree, made by ``build(tree, output)``."""
    if bpy.app.version < (5, 0, 0):   # Blender 5 gives every light its nodes, and always uses them
        light.data.use_nodes = True
    tree = light.data.node_tree
    output = next(node for node in tree.nodes if node.bl_idname == 'ShaderNodeOutputLight')
    for node in [node for node in tree.nodes if node != output]:
        tree.nodes.remove(node)
    build(tree, output)


def test_a_light_node_tree_with_a_constant_emission_bakes_as_cycles(stage):
    floor, cube = stage
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)

    def build(tree, output):
        emission = tree.nodes.new('ShaderNodeEmission')
        emission.inputs['Color'].default_value = (1.0, 0.4, 0.2, 1.0)
        emission.inputs['Strength'].default_value = 2.5
        tree.links.new(emission.outputs[0], output.inputs['Surface'])
    light_nodes(light, build)
    expected = cycles_bake(floor, [light], 1)
    select_only(floor)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    got = read_colors(floor.data, "LambertBake")[:, :3].astype(np.float64)
    lit = expected[:, 0] > 0.05 * expected[:, 0].max()
    np.testing.assert_allclose(np.median(got[lit] / expected[lit], axis=0), 1.0, atol=0.01)


def test_a_light_node_tree_it_cannot_read_is_named_in_a_warning(stage, capfd):
    floor, cube = stage
    light = add_light('POINT', "Lamp", location=(0.0, 0.0, 4.0), energy=300.0)

    def build(tree, output):
        emission = tree.nodes.new('ShaderNodeEmission')
        blackbody = tree.nodes.new('ShaderNodeBlackbody')
        blackbody.name = "Warm"
        tree.links.new(blackbody.outputs[0], emission.inputs['Color'])
        tree.links.new(emission.outputs[0], output.inputs['Surface'])
    light_nodes(light, build)
    select_only(floor)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    out = capfd.readouterr().out
    assert "Light 'Lamp'" in out and "Warm" in out


@pytest.mark.parametrize('muted', ['link', 'node'])
def test_a_muted_emission_gives_no_light_as_in_cycles(stage, muted):
    floor, cube = stage
    key = add_light('POINT', "Key", location=(0.5, 0.5, 3.0), energy=200.0)
    light = add_light('POINT', "Muted", location=(0.0, 0.0, 4.0), energy=300.0)

    def build(tree, output):
        emission = tree.nodes.new('ShaderNodeEmission')
        link = tree.links.new(emission.outputs[0], output.inputs['Surface'])
        link.is_muted, emission.mute = muted == 'link', muted == 'node'
    light_nodes(light, build)
    expected = cycles_bake(floor, [key, light], 1)[:, 0]
    got = ours(floor)
    share, error = agreement(got, expected, ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)


def test_a_portal_gives_no_light(stage):
    floor, cube = stage
    key = add_light('POINT', "Key", location=(0.0, 0.0, 4.0), energy=300.0)
    portal = add_light('AREA', "Portal", location=(0.0, 0.0, 2.5), target=(0.0, 0.0, 0.0), energy=500.0, size=2.0)
    portal.data.cycles.is_portal = True
    got = ours(floor)
    portal.hide_render = True   # Cycles (5.3) crashes on a portal without a world: its light is the key's alone
    expected = cycles_bake(floor, [key], 1)[:, 0]
    share, error = agreement(got, expected, ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)


def test_hair_which_casts_nothing_here_is_named_in_a_warning(stage, capfd):
    floor, cube = stage
    cube.modifiers.new("Hair", 'PARTICLE_SYSTEM').particle_system.settings.type = 'HAIR'
    add_light('POINT', location=(0.0, 0.0, 4.0), energy=300.0)
    ours(floor)
    assert "Object 'Cube': its hair particles cast no shadow" in capfd.readouterr().out


def test_a_rigid_body_casts_where_its_simulation_puts_it(stage):
    """A render difference elsewhere sends the bake through a copy of the scene, whose rigid
    body world has no cache: the cube must still cast from where it fell, as in Cycles."""
    floor, cube = stage
    scene = bpy.context.scene
    select_only(floor)
    bpy.ops.rigidbody.object_add(type='PASSIVE')
    cube.location = (0.4, -0.3, 3.0)
    select_only(cube)
    bpy.ops.rigidbody.object_add(type='ACTIVE')
    ball = bpy.data.objects.new("Elsewhere", bpy.data.meshes.new("Elsewhere"))
    scene.collection.objects.link(ball)
    ball.modifiers.new("Subdivision", 'SUBSURF').render_levels = 3   # a render difference
    for frame in range(1, 41):
        scene.frame_set(frame)
    assert cube.matrix_world.translation.z < 1.0   # it fell
    light = add_light('POINT', location=(-0.3, 0.2, 4.0), energy=300.0)
    assert_as_cycles(floor, [light])
    assert shadowed_share(floor) > 0.01
