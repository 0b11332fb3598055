# SPDX-License-Identifier: GPL-3.0-or-later
"""A property-based test of what casts: seeded random scenes of instances (nested collection
instances, Geometry Nodes instances, vertex instancers), render and viewport switches
(render-only and viewport-only modifiers, objects disabled in viewports, hidden ones) and far
objects, over a floor lit by one hard light; each floor's bake against Cycles' at 1 sample,
which is exact for a hard light.  The seeds are fixed, so a failure is reproducible."""

import math

import bmesh
import bpy
import numpy as np
import pytest

from helpers import add_light, cycles_bake, cycles_stage, geometry_nodes, read_colors, select_only
from test_shadows import agreement

SCENES = 24


def block(rng, name, collection):
    """A small box or ball at a random place over the floor, in ``collection``."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    if rng.random() < 0.5:
        bmesh.ops.create_cube(bm, size=float(rng.uniform(0.2, 0.6)))
    else:
        bmesh.ops.create_icosphere(bm, subdivisions=2, radius=float(rng.uniform(0.1, 0.3)))
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    obj.location = (float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-1.5, 1.5)), float(rng.uniform(0.3, 1.5)))
    obj.rotation_euler = tuple(rng.uniform(-math.pi, math.pi, 3))
    return obj


def hidden_collection(scene, name):
    collection = bpy.data.collections.new(name)
    scene.collection.children.link(collection)
    bpy.context.view_layer.layer_collection.children[name].exclude = True
    return collection


def add_piece(rng, scene, number):
    """One random way for something to cast (or not) as a render has it."""
    kind = str(rng.choice(['plain', 'nested', 'nodes', 'vertices', 'render only', 'viewport only', 'disabled',
                       'hidden', 'far']))
    name = f"{kind.title()} {number}"
    if kind == 'nested':
        inner = hidden_collection(scene, f"{name} inner")
        block(rng, f"{name} block", inner)
        outer = hidden_collection(scene, f"{name} outer")
        middle = bpy.data.objects.new(f"{name} middle", None)
        middle.instance_type, middle.instance_collection = 'COLLECTION', inner
        middle.location = tuple(rng.uniform(-0.3, 0.3, 3))
        outer.objects.link(middle)
        top = bpy.data.objects.new(name, None)
        top.instance_type, top.instance_collection = 'COLLECTION', outer
        scene.collection.objects.link(top)
        return kind
    obj = block(rng, name, scene.collection)
    if kind == 'nodes':   # itself on points of a scatter: the scatter casts the instances
        scatter = bpy.data.meshes.new(f"{name} points")
        scatter.from_pydata([tuple(rng.uniform(-0.8, 0.8, 2)) + (float(rng.uniform(0.0, 0.6)),) for _ in range(3)],
                            [], [])
        carrier = bpy.data.objects.new(f"{name} carrier", scatter)
        scene.collection.objects.link(carrier)
        carrier.location = obj.location
        obj.location = (0.0, 0.0, 0.0)
        hidden_collection(scene, f"{name} source").objects.link(obj)
        scene.collection.objects.unlink(obj)

        def build(tree, group_in, group_out):
            on_points, info = tree.nodes.new('GeometryNodeInstanceOnPoints'), tree.nodes.new('GeometryNodeObjectInfo')
            info.inputs['Object'].default_value = obj
            tree.links.new(group_in.outputs[0], on_points.inputs['Points'])
            tree.links.new(info.outputs['Geometry'], on_points.inputs['Instance'])
            tree.links.new(on_points.outputs['Instances'], group_out.inputs[0])
        geometry_nodes(carrier, build)
    elif kind == 'vertices':
        dots = bpy.data.meshes.new(f"{name} dots")
        dots.from_pydata([tuple(rng.uniform(-0.6, 0.6, 3)) for _ in range(3)], [], [])
        parent = bpy.data.objects.new(f"{name} parent", dots)
        scene.collection.objects.link(parent)
        parent.location = obj.location
        obj.location = (0.0, 0.0, 0.0)
        obj.parent = parent
        parent.instance_type = 'VERTS'
    elif kind in ('render only', 'viewport only'):
        array = obj.modifiers.new("Array", 'ARRAY')
        array.relative_offset_displace = tuple(rng.choice([-1.0, 1.0]) * rng.uniform(1.2, 2.0, 3) * [1, 1, 0])
        setattr(array, 'show_viewport' if kind == 'render only' else 'show_render', False)
    elif kind == 'disabled':
        obj.hide_viewport = True
    elif kind == 'hidden':
        obj.hide_set(True)
    elif kind == 'far':
        obj.location = tuple(rng.normal(size=3) * 10.0 ** rng.uniform(4, 6))
    return kind


def random_scene(seed):
    rng = np.random.default_rng(seed)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    cycles_stage(scene)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=30, y_subdivisions=30, size=5.0)
    floor = bpy.context.active_object
    kinds = [add_piece(rng, scene, number) for number in range(int(rng.integers(2, 5)))]
    if rng.random() < 0.5:
        light = add_light('POINT', location=(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 4.0),
                          energy=300.0)
    else:
        light = add_light('SUN', target=(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), -1.0),
                          energy=3.0)
    bpy.context.view_layer.update()
    return floor, light, kinds


@pytest.mark.parametrize('seed', range(SCENES))
def test_a_random_scene_casts_as_cycles_renders_it(scene, seed):
    floor, light, kinds = random_scene(seed)
    select_only(floor)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    got = read_colors(floor.data, "LambertBake")[:, 0].astype(np.float64)
    assert bpy.ops.lambert_bake.bake(shadows=False, attribute_name="Unshadowed") == {'FINISHED'}
    unshadowed = read_colors(floor.data, "Unshadowed")[:, 0].astype(np.float64)
    share, error = agreement(got, cycles_bake(floor, [light], 1)[:, 0], unshadowed)
    assert share >= 0.99 and error <= 0.02, (kinds, share, error)
