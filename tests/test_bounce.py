# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounced light against Cycles' Diffuse bake with its Direct and Indirect passes (no Color
pass), and against the energy balance of a closed room."""

import math

import bpy
import numpy as np
import pytest

from lambert_bake.kernels import bounce

from helpers import add_grid, add_light, cycles_bake_bounced, cycles_stage, diffuse_material, read_colors, \
    select_only

RAYS = 256   # ours and Cycles' samples: noise of a few per cent at most on these planes


def bake(objects, **options):
    from lambert_bake.engine import BakeSettings
    from lambert_bake.engine.bake.pipeline import bake as run
    settings = BakeSettings(**{'world': False, 'world_samples': RAYS, 'shadows': True, **options})
    result = run(bpy.context, settings, objects)
    return result, {obj.name: read_colors(obj.data, "LambertBake")[:, :3].astype(np.float64) for obj in objects}


def floor_and_wall(scene, floor_material=None, wall_colour=(0.8, 0.1, 0.1)):
    """A floor 2 wide at z = 0 and a wall 2 high at its +X edge, facing it, lit by a sun from
    above that the wall only sees through the floor."""
    cycles_stage(scene)
    if floor_material is None:
        floor_material = diffuse_material("White", (0.8, 0.8, 0.8))[0]
    floor = add_grid("Floor", 2.0, 16, material=floor_material)
    wall = add_grid("Wall", 2.0, 16, (1.0, 0.0, 1.0), (0.0, -math.pi / 2, 0.0),
                    diffuse_material("Red", wall_colour)[0])
    add_light('SUN', location=(0.0, 0.0, 5.0), target=(-0.3, 0.0, 0.0), energy=3.0)
    return floor, wall


def lit_share(ours, cycles, floor=0.01):
    """(sum ratio, median ratio, mean absolute error over the mean) where Cycles is above
    ``floor`` of its largest value, luminance-free: every channel."""
    lit = cycles > floor * cycles.max()
    return ours[lit].sum() / cycles[lit].sum(), float(np.median(ours[lit] / cycles[lit])), \
        float(np.abs(ours - cycles)[lit].mean() / cycles[lit].mean())


def test_one_bounce_between_two_coloured_planes_as_in_cycles(scene):
    floor, wall = floor_and_wall(scene)
    _, direct = bake([floor, wall])
    result, ours = bake([floor, wall], bounces=1)
    assert np.abs(direct["Wall"]).max() < 1e-6   # no direct light: all of it bounced
    for obj in (floor, wall):
        total, median, error = lit_share(ours[obj.name], cycles_bake_bounced(obj, RAYS, 1))
        assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.02 and error < 0.05, (obj.name, total, median,
                                                                                       error)
    # The sun lights the wall's back: its front has only the floor's light, which it gives
    # back at the second bounce.
    assert np.abs(ours["Floor"] - direct["Floor"]).max() < 1e-6
    assert not result.warnings
    from lambert_bake.engine import BakeSettings
    assert "from 1 light(s), 1 bounce(s) with REFERENCE" in result.summary(BakeSettings(bounces=1))


@pytest.mark.parametrize('bounces', [2, 4])
def test_several_bounces_as_in_cycles(scene, bounces):
    floor, wall = floor_and_wall(scene)
    _, direct = bake([floor, wall])
    _, ours = bake([floor, wall], bounces=bounces)
    for obj in (floor, wall):
        total, median, error = lit_share(ours[obj.name], cycles_bake_bounced(obj, RAYS, bounces))
        assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.02 and error < 0.05, (obj.name, total, median,
                                                                                       error)
    # The red wall gives the floor red light: most by the wall.
    bled = ours["Floor"] - direct["Floor"]
    x = np.array([(floor.matrix_world @ vertex.co).x for vertex in floor.data.vertices])
    near, far = (x > 0.5) & (x < 0.95), x < -0.5
    assert bled[near, 0].mean() > 4.0 * bled[near, 1].mean() > 0.0
    assert bled[near, 0].mean() > 2.0 * bled[far, 0].mean()


def closed_room(scene, albedo):
    """A cube room 2 wide seen from inside (each wall a 6 x 6 grid facing in), grey of
    ``albedo``, lit by a point light off its centre."""
    cycles_stage(scene)
    material = diffuse_material("Grey", (albedo,) * 3)[0]
    walls = []
    for number, (location, rotation) in enumerate([
            ((0, 0, -1), (0, 0, 0)), ((0, 0, 1), (math.pi, 0, 0)), ((-1, 0, 0), (0, math.pi / 2, 0)),
            ((1, 0, 0), (0, -math.pi / 2, 0)), ((0, -1, 0), (-math.pi / 2, 0, 0)), ((0, 1, 0), (math.pi / 2, 0, 0))]):
        walls.append(add_grid(f"Wall {number}", 2.0, 6, location, rotation, material))
    add_light('POINT', location=(0.3, 0.2, 0.4), energy=200.0)
    return walls


def test_bounces_in_a_closed_room_add_up_to_its_energy_balance_and_to_cycles(scene):
    """In a closed room of albedo a, the light bounced k times sums, over its area, to a^k
    times the direct light's sum (each wall gives back a of what it receives, and all of it
    reaches a wall): 8 bounces make 1 + a + ... + a^8 times the direct light, and no element is
    brighter than Cycles' bake of as many bounces (the light all but converged: a^9 = 0.2 %)."""
    albedo = 0.5
    walls = closed_room(scene, albedo)
    _, direct = bake(walls, domain='CORNER')
    sums = {0: sum(values.sum() for values in direct.values())}
    for bounces in (1, 2, 8):
        _, ours = bake(walls, domain='CORNER', bounces=bounces)
        sums[bounces] = sum(values.sum() for values in ours.values())
        expected = sum(albedo ** k for k in range(bounces + 1))
        assert sums[bounces] / sums[0] == pytest.approx(expected, rel=0.015), (bounces, sums[bounces] / sums[0])
    cycles = np.concatenate([cycles_bake_bounced(wall, 4 * RAYS, 8, 'CORNER') for wall in walls])
    baked = np.concatenate([ours[wall.name] for wall in walls])
    total, median, error = lit_share(baked, cycles)
    assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.02 and error < 0.05, (total, median, error)
    assert (baked <= 1.1 * cycles).all()


def colour_attribute_floor():
    """A floor coloured by a colour attribute, red at -X to blue at +X, through a Color
    Attribute node."""
    material, shader = diffuse_material("Painted", (1.0, 1.0, 1.0))
    node = material.node_tree.nodes.new('ShaderNodeVertexColor')
    node.layer_name = "Paint"
    material.node_tree.links.new(node.outputs['Color'], shader.inputs['Color'])
    return material


def image_floor():
    """A floor coloured by an image texture: a 4 x 4 checker of green and orange."""
    material, shader = diffuse_material("Checker", (1.0, 1.0, 1.0))
    image = bpy.data.images.new("Checker", 4, 4, float_buffer=True)
    rows, columns = np.indices((4, 4))
    pixels = np.where(((rows + columns) % 2 == 0)[..., None], [0.1, 0.7, 0.1, 1.0], [0.9, 0.4, 0.05, 1.0])
    image.pixels.foreach_set(pixels.astype(np.float32).reshape(-1))   # a float image: linear
    texture = material.node_tree.nodes.new('ShaderNodeTexImage')
    texture.image, texture.interpolation = image, 'Linear'
    material.node_tree.links.new(texture.outputs['Color'], shader.inputs['Color'])
    return material


def principled_floor():
    """A green Principled BSDF without specular: diffuse only, as Cycles bounces it."""
    material, shader = diffuse_material("Green", (0.1, 0.8, 0.2), 'ShaderNodeBsdfPrincipled')
    shader.inputs['Specular IOR Level' if bpy.app.version >= (4, 0, 0) else 'Specular'].default_value = 0.0
    return material


# Without material Cycles' surface is a Principled BSDF of Base Color 0.8 whose specular
# layer, not bounced here, makes its wall 4 % darker in Blender 5.3 and 1.4 % in 4.2
# (docs/accuracy.md).
DEFAULT_SURFACE = 1.04 if bpy.app.version >= (5, 0, 0) else 1.014


@pytest.mark.parametrize('kind, expected', [('attribute', 1.0), ('image', 1.0), ('principled', 1.0),
                                            ('none', DEFAULT_SURFACE)])
def test_the_floor_gives_back_its_own_colour_as_in_cycles(scene, kind, expected):
    """The wall is lit only by the floor: by its colour from a colour attribute, an image at
    its UVs, a Principled BSDF's Base Color, or Cycles' default surface without material."""
    materials = {'attribute': colour_attribute_floor, 'image': image_floor, 'principled': principled_floor}
    material = materials[kind]() if kind in materials else None
    floor, wall = floor_and_wall(scene, material, wall_colour=(0.8, 0.8, 0.8))
    if kind == 'none':
        floor.data.materials.clear()
    if kind == 'attribute':
        paint = floor.data.color_attributes.new("Paint", 'FLOAT_COLOR', 'POINT')
        x = np.array([vertex.co.x for vertex in floor.data.vertices]) * 0.5 + 0.5
        paint.data.foreach_set('color', np.stack([1.0 - x, 0.2 + 0 * x, x, 1.0 + 0 * x], axis=1).reshape(-1))
    result, ours = bake([wall], bounces=1)
    assert not result.warnings
    cycles = cycles_bake_bounced(wall, RAYS, 1)
    total, median, error = lit_share(ours["Wall"], cycles * expected)
    assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.03 and error < 0.05, (total, median, error)


def test_a_colour_not_read_exactly_is_the_viewport_colour_with_a_warning_naming_its_material(scene):
    material, shader = diffuse_material("Noisy", (1.0, 1.0, 1.0))
    noise = material.node_tree.nodes.new('ShaderNodeTexNoise')
    material.node_tree.links.new(noise.outputs['Color'], shader.inputs['Color'])
    material.diffuse_color = (0.0, 0.5, 0.0, 1.0)
    floor, wall = floor_and_wall(scene, material, wall_colour=(0.8, 0.8, 0.8))
    result, ours = bake([wall], bounces=1)
    assert any("Material 'Noisy'" in warning and "Viewport Display" in warning for warning in result.warnings)
    assert ours["Wall"][:, 1].mean() > 0.01 and np.abs(ours["Wall"][:, [0, 2]]).max() < 1e-6


@pytest.mark.parametrize('bounces', [1, 2])
def test_a_uniform_sky_lights_the_elements_through_the_rays_that_gather_their_bounces_as_in_cycles(
        scene, monkeypatch, bounces):
    """With bounces, a uniform world's light at the baked elements, and at the nodes that gather
    light bounced again, comes from the rays that gather (the world casts rays of its own only
    at the nodes of the last bounce), and the sky with its bounces is Cycles'."""
    from lambert_bake.engine.rays import indirect, visibility
    from procedural_sky import uniform_world
    floor, wall = floor_and_wall(scene)
    uniform_world(scene, (0.2, 0.3, 0.5), 1.0)
    lit, gathers = [], []
    world_steps, gather_steps_all = visibility.world_term_steps, indirect.gather_steps_all
    monkeypatch.setattr(visibility, 'world_term_steps',
                        lambda source, *arguments: lit.append(source) or world_steps(source, *arguments))

    def gather_kept(*arguments):
        gathers.append((yield from gather_steps_all(*arguments)))
        return gathers[-1]
    monkeypatch.setattr(indirect, 'gather_steps_all', gather_kept)
    result, ours = bake([floor, wall], world=True, bounces=bounces)
    assert {type(source).__name__ for source in lit} <= {'WorldArrays'}   # never the baked meshes
    (gather,) = gathers
    assert len(gather.gathering) == len(gather.own_sky) and (len(gather.gathering) > 0) == (bounces > 1)
    # The world's rays at the nodes of the last bounce alone (here the rays of 2 bounces find no new node).
    assert sum(source.size for source in lit) == gather.nodes.size - len(np.unique(gather.gathering))
    cycles = {obj.name: cycles_bake_bounced(obj, RAYS, bounces) for obj in (floor, wall)}
    for obj in (floor, wall):
        total, median, error = lit_share(ours[obj.name], cycles[obj.name])
        assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.02 and error < 0.03, (obj.name, total, median,
                                                                                       error)
    assert not result.warnings
    if bounces > 1:   # the floor alone: the wall's nodes find the floor, whose nodes (the last bounce's) take the world's rays
        lit.clear(), gathers.clear()
        _, ours = bake([floor], world=True, bounces=bounces)
        (gather,) = gathers
        assert sum(source.size for source in lit) == gather.nodes.size - len(np.unique(gather.gathering)) > 0
        total, median, error = lit_share(ours[floor.name], cycles[floor.name])
        assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.02 and error < 0.03, (total, median, error)


def test_bounced_light_is_the_same_every_bake(scene):
    floor, wall = floor_and_wall(scene)
    _, first = bake([floor, wall], bounces=2, world_samples=16)
    select_only(floor)
    _, second = bake([floor, wall], bounces=2, world_samples=16)
    assert all(np.array_equal(first[name], second[name]) for name in first)


def test_bounced_light_is_the_same_with_the_casters_in_several_ray_trees(scene, monkeypatch):
    """A bake of short steps cuts the casters into ray trees of at most ``TREE_TRIANGLES``:
    each ray's hit is then the nearest over the trees, as one tree's.  The floor's rays up
    meet a small plane and, through it, a wide one above, the casters cut across into slabs
    of a tree each."""
    from lambert_bake.engine import BakeSettings, bake_steps
    from lambert_bake.engine.rays import raycast
    from lambert_bake.kernels.rays import finished
    cycles_stage(scene)
    white = diffuse_material("White", (0.8, 0.8, 0.8))[0]
    floor = add_grid("Floor", 2.0, 16, material=white)
    add_grid("Near", 1.0, 16, (0.0, 0.0, 0.5), material=white)
    add_grid("Far", 2.0, 16, (0.0, 0.0, 1.0), material=white)
    add_light('POINT', location=(0.0, 0.0, 0.25), energy=20.0)   # lights the planes' undersides
    _, one_tree = bake([floor], bounces=1, world_samples=16)
    _, direct = bake([floor], world_samples=16)
    monkeypatch.setattr(raycast, 'TREE_TRIANGLES', 300)   # each plane's 512 triangles in slabs
    made = []
    slab_tree = raycast._slab_tree
    monkeypatch.setattr(raycast, '_slab_tree', lambda *arguments: made.append(1) or slab_tree(*arguments))
    select_only(floor)
    finished(bake_steps(bpy.context, BakeSettings(world=False, world_samples=16, shadows=True, bounces=1,
                                                  attribute_name="Trees"), short_steps=True))
    assert len(made) >= 6
    trees = read_colors(floor.data, "Trees")[:, :3].astype(np.float64)
    bounced = one_tree["Floor"] - direct["Floor"]
    assert bounced.max() > 0.05 * direct["Floor"].max()
    assert np.abs(trees - one_tree["Floor"]).max() <= 1e-3 * bounced.max()


@pytest.mark.parametrize('light', ['AREA', 'EMISSIVE'])
@pytest.mark.parametrize('bounces', [1, 4])
def test_the_cornell_box_as_in_cycles_at_the_default_rays(scene, light, bounces):
    """Red and green walls, two white boxes, a ceiling light (an area light, or an emissive
    panel of as much power): every mesh's median within 3 % of Cycles' and its mean absolute
    error within 5 % at the default 64 rays (Cycles at 512 samples)."""
    from cornell_box import cornell_box
    cycles_stage(scene)
    meshes, _ = cornell_box(light, 16)
    result, ours = bake(meshes, bounces=bounces, world_samples=64)
    assert not result.warnings
    baked = np.concatenate([ours[obj.name] for obj in meshes])
    cycles = np.concatenate([cycles_bake_bounced(obj, 2 * RAYS, bounces) for obj in meshes])
    total, median, error = lit_share(baked, cycles)
    assert abs(total - 1.0) < 0.03 and abs(median - 1.0) < 0.03 and error < 0.05, (total, median, error)
    # Colour bleeds: the floor is redder by the red wall than by the green one.
    floor = ours["Floor"]
    x = np.array([vertex.co.x for vertex in meshes[0].data.vertices])
    assert (floor[x < -0.7, 0] / floor[x < -0.7, 1]).mean() > 1.1 * (floor[x > 0.7, 0] / floor[x > 0.7, 1]).mean()


def emissive_tube(segments, rings):
    """A tube 1 long and 0.04 wide along X, 0.5 above the floor, emitting 20."""
    material, node = diffuse_material("Neon", (1.0, 0.6, 0.2), 'ShaderNodeEmission')
    node.inputs['Strength'].default_value = 20.0
    bpy.ops.mesh.primitive_cylinder_add(vertices=segments, radius=0.02, depth=1.0, location=(0.0, 0.0, 0.5),
                                        rotation=(0.0, math.pi / 2, 0.0))
    tube = bpy.context.active_object
    if rings > 1:
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='SELECT')
        bpy.ops.mesh.subdivide(number_cuts=rings - 1)
        bpy.ops.object.mode_set(mode='OBJECT')
    tube.data.materials.append(material)
    return tube


@pytest.mark.parametrize('rings', [1, 8])
def test_an_emissive_tube_lights_the_floor_as_in_cycles_without_bounces(scene, rings):
    """A neon tube (a closed mesh: its inner side's light stays in it) lights the floor
    exactly where nothing is in the way, its shadow under a plane sampled: no speckles at the
    default 16 shadow samples."""
    cycles_stage(scene)
    floor = add_grid("Floor", 2.0, 16, material=diffuse_material("White", (0.8, 0.8, 0.8))[0])
    add_grid("Blocker", 0.3, 1, (0.3, 0.0, 0.25))   # a shadow under the tube
    emissive_tube(32, rings)
    result, ours = bake([floor], world_samples=64)
    assert not result.warnings
    cycles = cycles_bake_bounced(floor, 4 * RAYS, 0)
    total, median, error = lit_share(ours["Floor"], cycles)
    assert abs(total - 1.0) < 0.02 and abs(median - 1.0) < 0.02 and error < 0.04, (total, median, error)


def test_a_lone_floor_bounces_nothing_and_bakes_as_in_cycles(scene):
    """Its rays meet no caster: no nodes, no bounced light, its direct light as Cycles'."""
    floor, _ = floor_and_wall(scene)
    bpy.data.objects.remove(bpy.data.objects["Wall"])
    result, ours = bake([floor], bounces=2)
    total, median, error = lit_share(ours["Floor"], cycles_bake_bounced(floor, 16, 2))
    assert abs(total - 1.0) < 0.01 and abs(median - 1.0) < 0.01 and error < 0.01, (total, median, error)
    assert not result.warnings


@pytest.mark.parametrize('carried_most', [bounce.CARRIED_MOST, 0])   # rays kept as they carry light, or not
def test_live_relighting_moves_the_bounced_light_with_the_light_without_casting_the_bounces_again(
        scene, monkeypatch, carried_most):
    from helpers import live_session, relight
    monkeypatch.setattr(bounce, 'CARRIED_MOST', carried_most)
    floor, wall = floor_and_wall(scene)
    bpy.data.objects.remove(next(obj for obj in scene.objects if obj.type == 'LIGHT'))
    lamp = add_light('POINT', "Lamp", location=(-0.4, 0.2, 1.2), energy=60.0)
    add_light('POINT', "Still", location=(0.4, 0.5, 0.8), energy=20.0, color=(1.0, 0.5, 0.2))
    options = scene.lambert_bake
    options.bounces, options.world, options.world_samples, options.shadows = 2, False, 32, True
    with live_session(wall) as live:
        bpy.context.evaluated_depsgraph_get()
        gather = next(value for key, value in live.visibility.surfaces.items() if key[0] == 'gather')
        casts = live.visibility.casts
        for step, location in enumerate([(0.0, 0.0, 1.1), (0.3, -0.3, 1.0)]):
            terms = list(gather.terms)
            lamp.location = location   # the light moves: its own shadow rays, at the wall and where light bounces
            relight()
        # The lamp's shadow rays twice at the wall and at the nodes; the still light's at the
        # nodes once (the first bake lit them as they were found, its terms not kept apart).
        assert live.visibility.casts == casts + 5
        assert next(value for key, value in live.visibility.surfaces.items() if key[0] == 'gather') is gather
        # The still light's bounce is kept from the re-bake before, the lamp's carried again;
        # rays that cannot be kept carry the lights' sum each time.
        assert (gather.carried is not None) == (carried_most > 0)
        kept_again = sum(any(pair is kept for kept in terms) for pair in gather.terms)
        assert (len(gather.terms), kept_again) == ((2, 1) if carried_most else (0, 0))
        relit = read_colors(wall.data, "LambertBake")[:, :3]
    _, fresh = bake([wall], bounces=2, world_samples=32)
    # The same rays and nodes, but the lattices cut where the light first was (0.08 % here).
    assert np.allclose(relit, fresh["Wall"], rtol=0.0, atol=0.005 * relit.max()) and relit.max() > 0.05
    assert relit.sum() == pytest.approx(fresh["Wall"].sum(), rel=1e-3)


@pytest.mark.parametrize('bounces', [1, 2])
def test_a_live_session_keeps_its_bounce_rays_when_the_sky_goes_dark_and_lights_again(scene, bounces):
    """The sky's share is made with every gather, whether the world takes it or not: a sky of
    strength 0 (no world to the bake) and then 1 again casts no bounce ray and gives the first
    bake back, the nodes that gather lit by the sky their own rays see, as in the first bake."""
    from helpers import live_session, relight
    from procedural_sky import uniform_world
    floor, wall = floor_and_wall(scene)
    world = uniform_world(scene, (0.2, 0.3, 0.5), 1.0)
    options = scene.lambert_bake
    options.bounces, options.world, options.world_samples, options.shadows = bounces, True, 32, True
    with live_session(floor) as live:
        bpy.context.evaluated_depsgraph_get()
        gathers = lambda: [value for key, value in live.visibility.surfaces.items() if key[0] == 'gather']
        (gather,) = gathers()
        lit = read_colors(floor.data, "LambertBake")[:, :3].copy()
        for strength in (0.0, 1.0):
            world.node_tree.nodes['Background'].inputs['Strength'].default_value = strength
            world.update_tag()
            relight()
            assert len(gathers()) == 1 and gathers()[0] is gather
            if not strength:
                dark = read_colors(floor.data, "LambertBake")[:, :3].copy()
        again = read_colors(floor.data, "LambertBake")[:, :3]
    assert dark.max() < 0.9 * lit.max()
    # The same rays: the same light (a node's sky from the world's rays instead was 0.3 % off).
    assert np.allclose(again, lit, rtol=0.0, atol=1e-5 * lit.max())


@pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'),
                    reason="this bpy module (before 4.4) has no OpenImageIO to expose: no comparison")
def test_the_comparison_bounces_the_same_light_for_every_method(scene, tmp_path):
    """The paper's methods change only the direct light: each method's compared bake less its
    own direct bake is the same bounced light, the exact cosine's, and the report says so."""
    import json
    floor, wall = floor_and_wall(scene)
    options = scene.lambert_bake
    options.bounces, options.world, options.world_samples, options.shadows = 1, False, 32, True
    select_only(floor, wall)
    assert bpy.ops.lambert_bake.compare(directory=str(tmp_path)) == {'FINISHED'}
    (folder,) = [path for path in tmp_path.iterdir() if path.is_dir()]
    report = json.loads((folder / "report.json").read_text())
    assert report['scene']['bounces'] == 1 and "change only the direct light" in (folder / "report.md").read_text()
    bounced = []
    for entry in report['methods']:
        method, *table = entry['label'].split()   # REFERENCE, INTEGRATED 21, SQRT_TABLE 201 NEAREST
        table = dict(zip(('table_size', 'rounding'), [int(table[0])] + table[1:])) if table else {}
        compared = np.concatenate([read_colors(obj.data, entry['attribute'])[:, :3] for obj in (floor, wall)])
        _, direct = bake([floor, wall], method=method, world_samples=32, **table)
        bounced.append(compared - np.concatenate([direct["Floor"], direct["Wall"]]))
    assert len(bounced) >= 3 and bounced[0][:, 0].max() > 0.05
    assert all(np.allclose(light, bounced[0], rtol=1e-4, atol=1e-5) for light in bounced[1:])
