# SPDX-License-Identifier: GPL-3.0-or-later
"""The world's light and the AO bake against Cycles: a uniform world and an equirectangular
image over a floor with a cube standing over it, against converged Cycles; an open floor
exactly as Cycles has it; casters as shadows have them; the same colours every time; live
relighting that keeps the world's rays; what the world reader refuses to guess."""

import bpy
import numpy as np
import pytest

from helpers import add_light, cycles_bake, cycles_bake_world, cycles_stage, live_session, read_colors, relight, select_only, world_vertices
from lambert_bake.engine import LIVE
from lambert_bake.engine.scene.world import image_pixels, srgb_to_linear
from procedural_sky import image_world, uniform_world

CONVERGED = 1024   # Cycles' samples for a reference whose noise is well under 1 %
SKY, STRENGTH = (0.2, 0.4, 0.8), 2.0


@pytest.fixture
def stage(scene):
    """A floor grid, a cube standing over it and a ball beside; Cycles set up; shadows on."""
    cycles_stage(scene, scene.world)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=24, y_subdivisions=24, size=4.0)
    floor = bpy.context.active_object
    floor.name = "Floor"
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.6))
    cube = bpy.context.active_object
    cube.name = "Cube"
    select_only(floor)
    return floor, cube


def ours(obj, name="LambertBake", **options):
    select_only(obj)
    assert bpy.ops.lambert_bake.bake(attribute_name=name, **options) == {'FINISHED'}
    return read_colors(obj.data, name)[:, :3].astype(np.float64)


def assert_as_converged_cycles(got, expected, median=0.02, mean=0.03):
    """The issue's accuracy: per channel, the median ratio within 2 % and the mean absolute
    error within 3 % of the mean."""
    lit = expected.max(axis=1) > 1e-3
    ratio = np.median(got[lit] / np.maximum(expected[lit], 1e-9), axis=0)
    error = np.abs(got - expected).mean(axis=0) / expected.mean(axis=0)
    assert np.all(np.abs(ratio - 1.0) < median), ratio
    assert np.all(error < mean), error


def test_an_open_floor_gets_the_worlds_colour_times_strength_exactly(stage):
    floor, cube = stage
    cube.hide_render = True
    uniform_world(bpy.context.scene, SKY, STRENGTH)
    got = ours(floor)
    assert np.array_equal(got, np.broadcast_to(np.float32(SKY) * np.float32(STRENGTH), got.shape))
    assert np.allclose(cycles_bake_world(floor, 1), got, rtol=1e-5)   # the value Cycles gives


def test_a_uniform_world_under_a_cube_as_converged_cycles(stage):
    floor, cube = stage
    uniform_world(bpy.context.scene, SKY, STRENGTH)
    got = ours(floor)
    expected = cycles_bake_world(floor, CONVERGED)
    assert got.min() < 0.2 * got.max()   # the cube does shade the floor
    assert_as_converged_cycles(got, expected)


@pytest.mark.parametrize('rotation, sun', [((0.0, 0.0, 0.0), 20.0), ((0.3, 0.0, 1.2), 20.0),
                                           ((0.3, 0.0, 1.2), 1000.0)])
def test_an_equirectangular_world_as_converged_cycles(stage, rotation, sun):
    """Its sun 20 or 1000 times its sky (found by the rays drawn from the image's light)."""
    floor, cube = stage
    image_world(bpy.context.scene, rotation, sun=sun)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(1.2, 1.2, 0.8))
    ball = bpy.context.active_object
    for obj in (floor, ball):   # a floor faces the zenith; the ball every way
        # The cube's edge across the sky's horizon and sun: 3.0 to 3.4 % at the default samples.
        assert_as_converged_cycles(ours(obj), cycles_bake_world(obj, CONVERGED), mean=0.04)


def test_the_ao_bake_as_cycles_ao_bake(stage):
    floor, cube = stage
    world = uniform_world(bpy.context.scene, SKY, STRENGTH)
    world.light_settings.distance = 0.8   # the cube's top, 1.1 up, is beyond it from the floor
    got = ours(floor, bake_type='AO')
    assert np.array_equal(got[:, 0], got[:, 1]) and np.array_equal(got[:, 0], got[:, 2])   # grey
    expected = cycles_bake_world(floor, CONVERGED, 'AO')
    assert_as_converged_cycles(got, expected)
    farther = ours(floor, "Farther", bake_type='AO', ao_distance=5.0)
    assert (farther <= got + 1e-6).all() and farther.mean() < got.mean() - 0.01


def smooth_tent(slope=np.radians(30.0), rows=5, custom_normals=False):
    """Two faces 2 wide meeting at a ridge along y at z 1, each sloping down by ``slope``,
    smooth-shaded: at the ridge a corner's normal is straight up, ``slope`` from its face's;
    ``custom_normals``: the same normals set as custom normals (as an imported mesh has)."""
    run, drop = 2.0 * np.cos(slope), 1.0 - 2.0 * np.sin(slope)
    vertices = [point for y in np.linspace(-1.0, 1.0, rows) for point in ((-run, y, drop), (0.0, y, 1.0), (run, y, drop))]
    faces = [square for j in range(0, 3 * (rows - 1), 3) for square in ((j + 1, j + 4, j + 3, j), (j + 2, j + 5, j + 4, j + 1))]
    mesh = bpy.data.meshes.new("Tent")
    mesh.from_pydata(vertices, [], faces)
    mesh.shade_smooth()
    if custom_normals:   # Blender 5.3's Mesh.polygon_normals then holds no face's normal
        mesh.normals_split_custom_set_from_vertices([tuple(normal.vector) for normal in mesh.vertex_normals])
    tent = bpy.data.objects.new("Tent", mesh)
    bpy.context.scene.collection.objects.link(tent)
    bpy.context.view_layer.update()
    corner_vertices = np.array([loop.vertex_index for loop in mesh.loops])
    face_x = np.repeat([polygon.normal.x for polygon in mesh.polygons], [polygon.loop_total for polygon in mesh.polygons])
    ridge = np.array(vertices)[corner_vertices, 0] == 0.0
    return tent, ridge & (face_x < 0.0), ridge & (face_x > 0.0)


@pytest.mark.parametrize('custom_normals, bounces', [(False, 0), (True, 0), (False, 1)])
def test_light_from_below_a_smooth_corners_face_reaches_nothing_as_in_cycles(scene, custom_normals, bounces):
    """A smooth corner is lit by its normal, but Cycles takes no light from below its face:
    at a ridge whose faces slope 30 degrees, an open sky gives each corner the sky above its
    face, (1 + cos 30) / 2 of it, and a low sun that lights one face lights none of the other
    face's corners, whose normals still face it.  With bounces (none here: the tent sees
    nothing of itself) the sky comes through the rays that gather them, the same."""
    cycles_stage(scene, scene.world)
    uniform_world(scene, (1.0, 1.0, 1.0), 1.0)
    tent, away, facing = smooth_tent(custom_normals=custom_normals)
    got = ours(tent, domain='CORNER', world_samples=256, bounces=bounces)[:, 0]
    expected = cycles_bake_world(tent, CONVERGED, domain='CORNER')[:, 0]
    above_face = (1.0 + np.cos(np.radians(30.0))) / 2.0
    for ridge in (away, facing):
        np.testing.assert_allclose(got[ridge].mean(), above_face, rtol=0.01)
        np.testing.assert_allclose(expected[ridge].mean(), above_face, rtol=0.01)   # Cycles' value
    assert np.all(got[~(away | facing)] == 1.0)   # a corner whose normal is its face's sees all of the sky
    uniform_world(scene, (1.0, 1.0, 1.0), 0.0)
    sun = add_light('SUN', location=(5.0, 0.0, 2.0), target=(0.0, 0.0, 1.0), energy=3.0)
    got = ours(tent, "Sun", domain='CORNER', bounces=bounces)[:, 0]
    expected = cycles_bake(tent, [sun], 16, domain='CORNER')[:, 0]
    assert np.all(got[away] == 0.0) and np.all(expected[away] == 0.0)
    np.testing.assert_allclose(got[facing], expected[facing], rtol=0.01)
    assert got[facing].min() > 0.1


def room_corner(welded, cuts=8, size=2.0):
    """A floor (z 0, x from 0 to ``size``, facing up) and a wall (x 0, facing the floor)
    standing on its edge, flat-shaded: one mesh sharing the edge's vertices (``welded``) or
    two objects that only touch there, as rooms are modelled.  Returns what holds the floor."""
    steps, across, row = np.linspace(0.0, size, cuts + 1), np.linspace(-size / 2, size / 2, cuts + 1), cuts + 1
    floor = [(x, y, 0.0) for x in steps for y in across]
    squares = [(i * row + j, (i + 1) * row + j, (i + 1) * row + j + 1, i * row + j + 1)
               for i in range(cuts) for j in range(cuts)]
    wall = [(0.0, y, z) for z, y, _ in floor]   # the floor turned up about its edge
    wall_squares = [tuple(reversed(square)) for square in squares]   # facing the floor
    if welded:   # the wall's foot is the floor's first row
        wall_index = [j if j < row else len(floor) + j - row for j in range(len(wall))]
        parts = [("Corner", floor + wall[row:], squares + [tuple(wall_index[k] for k in square)
                                                           for square in wall_squares])]
    else:
        parts = [("Floor", floor, squares), ("Wall", wall, wall_squares)]
    objects = []
    for name, vertices, faces in parts:
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(vertices, [], faces)
        objects.append(bpy.data.objects.new(name, mesh))
        bpy.context.scene.collection.objects.link(objects[-1])
    bpy.context.view_layer.update()
    return objects[0]


@pytest.mark.parametrize('welded, domain', [(True, 'CORNER'), (False, 'CORNER'), (False, 'POINT')])
def test_where_a_wall_meets_the_floor_the_wall_stops_the_rays_as_in_cycles(scene, welded, domain):
    """Where a floor meets a wall, the floor's corners lie on the wall: rays started off the
    floor along its normal would start on the wall, which stops them all; started along
    themselves, those into the wall would start behind it and escape (AO 1.9 times Cycles' on
    the Sponza's floor).  A step into the floor starts them in front of the wall."""
    scene.render.engine, scene.cycles.device = 'CYCLES', 'CPU'
    uniform_world(scene, SKY, STRENGTH).light_settings.distance = 0.5
    baked = room_corner(welded)
    got = ours(baked, bake_type='AO', domain=domain)[:, 0]
    expected = cycles_bake_world(baked, CONVERGED, 'AO', domain)[:, 0]
    positions = world_vertices(baked, domain)[0]
    seam = (positions[:, 0] == 0.0) & (positions[:, 2] == 0.0)
    assert 0.4 < np.median(expected[seam]) < 0.6   # the wall takes half of a seam corner's sky
    np.testing.assert_allclose(np.median(got[seam] / expected[seam]), 1.0, atol=0.05)
    assert_as_converged_cycles(got[:, None], expected[:, None])


def test_a_world_bake_needs_no_light_and_an_ao_bake_no_world(stage):
    floor, cube = stage
    assert bpy.context.scene.world is None
    with pytest.raises(RuntimeError, match="No lights"):
        bpy.ops.lambert_bake.bake()
    got = ours(floor, bake_type='AO')    # Blender's AO distance without a world: 10
    assert 0.0 < got.min() < 0.9 and got.max() <= 1.0
    uniform_world(bpy.context.scene, SKY, STRENGTH)
    with pytest.raises(RuntimeError, match="No lights"):
        bpy.ops.lambert_bake.bake(world=False)


def test_a_mesh_without_shadow_visibility_does_not_occlude_the_world(stage):
    floor, cube = stage
    uniform_world(bpy.context.scene, SKY, STRENGTH)
    cube.visible_shadow = False
    got = ours(floor)
    assert np.array_equal(got, np.broadcast_to(np.float32(SKY) * np.float32(STRENGTH), got.shape))


def test_the_worlds_light_adds_to_the_lights_and_to_ambient(stage):
    floor, cube = stage
    sun = add_light('SUN', location=(0.0, 0.0, 5.0), energy=2.0)
    lights_only = ours(floor, "Lights")
    uniform_world(bpy.context.scene, SKY, STRENGTH)
    sun.hide_render = True
    world_only = ours(floor, "World")
    with_ambient = ours(floor, "Ambient", ambient=(0.1, 0.1, 0.1))
    sun.hide_render = False
    everything = ours(floor, "Everything", ambient=(0.1, 0.1, 0.1))
    assert np.allclose(with_ambient, world_only + 0.1, atol=1e-6)
    assert np.allclose(everything, lights_only + world_only + 0.1, atol=1e-5)
    assert np.array_equal(ours(floor, "Off", world=False), lights_only)


@pytest.mark.parametrize('make_world', [lambda scene: uniform_world(scene, SKY, STRENGTH), image_world])
def test_the_same_colours_every_bake_and_for_any_thread_count(stage, make_world):
    floor, cube = stage
    make_world(bpy.context.scene)
    first = ours(floor, "First", threads=1)
    assert np.array_equal(first, ours(floor, "Second", threads=1))
    assert np.array_equal(first, ours(floor, "Threads", threads=2))


def sky_texture(tree, into):
    sky = tree.nodes.new('ShaderNodeTexSky')
    sky.sun_elevation, sky.sun_rotation = 0.6, 0.8
    tree.links.new(sky.outputs['Color'], into)


def gradient(tree, into):
    coordinates = tree.nodes.new('ShaderNodeTexCoord')
    ramp = tree.nodes.new('ShaderNodeTexGradient')
    ramp.gradient_type = 'LINEAR'   # brighter towards +X, black on the -X half
    tree.links.new(coordinates.outputs['Generated'], ramp.inputs['Vector'])
    tree.links.new(ramp.outputs['Color'], into)


def mixed_shaders(tree, _into):
    """Two Backgrounds mixed: a Gradient's and an orange one, half and half."""
    background, output = tree.nodes['Background'], tree.nodes['World Output']
    gradient(tree, background.inputs['Color'])
    orange = tree.nodes.new('ShaderNodeBackground')
    orange.inputs['Color'].default_value = (1.0, 0.5, 0.1, 1.0)
    mix = tree.nodes.new('ShaderNodeMixShader')
    tree.links.new(background.outputs[0], mix.inputs[1])
    tree.links.new(orange.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], output.inputs['Surface'])


@pytest.mark.parametrize('shader', [sky_texture, gradient, mixed_shaders], ids=['sky texture', 'gradient', 'mix'])
def test_any_world_cycles_renders_lights_the_bake_as_cycles(stage, shader):
    floor, cube = stage
    world = uniform_world(bpy.context.scene, SKY, 1.0)
    shader(world.node_tree, world.node_tree.nodes['Background'].inputs['Color'])
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(1.2, 1.2, 0.8))
    ball = bpy.context.active_object
    for obj in (floor, ball):   # the gradient's black half: an edge across every sky, 4.2 % at 64 rays
        assert_as_converged_cycles(ours(obj), cycles_bake_world(obj, CONVERGED), mean=0.05)


def test_an_environment_without_its_image_is_magenta_as_in_cycles(stage):
    floor, cube = stage
    world = image_world(bpy.context.scene)
    cube.hide_render = True
    next(node for node in world.node_tree.nodes if node.bl_idname == 'ShaderNodeTexEnvironment').image = None
    got = ours(floor)
    assert np.allclose(got, np.broadcast_to([1.5, 0.0, 1.5], got.shape))
    assert np.allclose(np.median(cycles_bake_world(floor, 64), axis=0), got[0], rtol=0.01)


def test_a_byte_image_is_read_in_linear_light():
    image = bpy.data.images.new("Bytes", 4, 2)
    values = np.linspace(0.0, 1.0, 4 * 2 * 4, dtype=np.float32)
    values[3::4] = 1.0   # opaque: a transparent image is for a render to read
    image.pixels.foreach_set(values)
    got = image_pixels(image)
    stored = np.round(values.reshape(2, 4, 4)[..., :3] * 255.0) / 255.0   # what 8 bits keep
    assert np.allclose(got, srgb_to_linear(stored), atol=1e-6)
    expected = np.where(stored <= 0.04045, stored / 12.92, ((stored + 0.055) / 1.055) ** 2.4)
    assert np.allclose(got, expected, atol=1e-6)
    bpy.data.images.remove(image)


@pytest.fixture(params=[0, 1], ids=["direct", "bounced"])
def live_world(stage, request):
    """The stage under a uniform sky, live, with no bounce or with one (the sky then through
    the rays that gather it)."""
    floor, cube = stage
    uniform_world(bpy.context.scene, SKY, STRENGTH)
    bpy.context.scene.lambert_bake.bounces = request.param
    with live_session(floor):
        yield floor, cube


def test_live_relighting_keeps_the_worlds_rays_until_a_caster_moves(live_world):
    """A brighter sky casts nothing (with bounces, the nodes where light bounces are lit again
    once, their terms then kept apart); a moved caster casts again: the floor's world, or,
    with bounces, the rays that gather them and the floor's sky with them (the nodes' light
    of a first bake is not counted among the casts)."""
    floor, cube = live_world
    bounced = bpy.context.scene.lambert_bake.bounces > 0
    bpy.context.evaluated_depsgraph_get()
    casts = LIVE.visibility.casts
    kept_surfaces = LIVE.visibility.surfaces.copy()   # with bounces, the gather
    before = read_colors(floor.data, "LambertBake")[:, :3].copy()
    background = bpy.context.scene.world.node_tree.nodes['Background']
    background.inputs['Strength'].default_value = 2.0 * STRENGTH   # brighter: no ray
    bpy.context.scene.world.update_tag()
    relight()
    brighter = LIVE.visibility.casts
    assert brighter == casts + bounced
    # The nodes' sky at its own samples, spread again over all of them at once (0.7 % here).
    np.testing.assert_allclose(read_colors(floor.data, "LambertBake")[:, :3], 2.0 * before, rtol=1e-6,
                               atol=0.01 * 2.0 * before.max() if bounced else 0.0)
    assert all(LIVE.visibility.surfaces[key] is value for key, value in kept_surfaces.items())
    cube.location.x += 1.0                                           # a caster moves: cast again
    relight()
    assert LIVE.visibility.casts == brighter + (not bounced)   # with bounces, no world ray at the floor
    assert bounced == bool(kept_surfaces) and not any(LIVE.visibility.surfaces.get(key) is value
                                                      for key, value in kept_surfaces.items())
    moved = read_colors(floor.data, "LambertBake")[:, :3]
    assert not np.allclose(moved, 2.0 * before, atol=0.01)
    bpy.context.evaluated_depsgraph_get()
    assert not LIVE.pending



def test_a_world_of_strength_zero_bakes_black_and_is_not_called_no_world(stage, capfd):
    floor, cube = stage
    uniform_world(bpy.context.scene, SKY, 0.0)
    got = ours(floor)
    assert not got.any() and not cycles_bake_world(floor, 1).any()
    out = capfd.readouterr().out
    assert "World 'Sky' gives no light" in out and "No lights" not in out


def test_a_world_invisible_to_diffuse_rays_gives_no_light_as_in_cycles(stage, capfd):
    floor, cube = stage
    world = uniform_world(bpy.context.scene, SKY, STRENGTH)
    add_light('POINT', "Lamp", location=(0.5, 0.5, 3.0), energy=200.0)
    world.cycles_visibility.diffuse = False
    got = ours(floor)
    expected = cycles_bake_world(floor, 1)   # the world alone: Cycles gives it nothing
    assert not expected.any()
    without_world = ours(floor, "NoWorld", world=False)
    np.testing.assert_array_equal(got, without_world)
    assert "Diffuse ray visibility is off" in capfd.readouterr().out


def test_a_light_path_node_in_the_world_is_named_in_a_warning(stage, capfd):
    floor, cube = stage
    world = uniform_world(bpy.context.scene, SKY, STRENGTH)
    tree = world.node_tree
    path = tree.nodes.new('ShaderNodeLightPath')
    mix = tree.nodes.new('ShaderNodeMixRGB')
    tree.links.new(path.outputs['Is Camera Ray'], mix.inputs['Fac'])
    tree.links.new(mix.outputs['Color'], tree.nodes['Background'].inputs['Color'])
    ours(floor)
    assert "Light Path" in capfd.readouterr().out
