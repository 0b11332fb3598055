# SPDX-License-Identifier: GPL-3.0-or-later
"""The Cornell box, for the bounced light's tests and benchmark: a room 2 wide, open at the
front (-Y), its left wall red and right wall green, two white boxes, lit from the ceiling by
an area light or by an emissive panel.  The colours are the original's (Cornell University,
1984), linear."""

import math

import bmesh
import bpy

RED, GREEN, WHITE = (0.63, 0.065, 0.05), (0.14, 0.45, 0.091), (0.725, 0.71, 0.68)
PANEL = 0.5          # the light's side
LIGHT_POWER = 40.0   # watts of the area light; the panel emits as much


def _material(name, rgb, emission=0.0):
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    output = tree.nodes.new('ShaderNodeOutputMaterial')
    if emission:
        shader = tree.nodes.new('ShaderNodeEmission')
        shader.inputs['Color'].default_value = (*rgb, 1.0)
        shader.inputs['Strength'].default_value = emission
    else:
        shader = tree.nodes.new('ShaderNodeBsdfDiffuse')
        shader.inputs['Color'].default_value = (*rgb, 1.0)
    tree.links.new(shader.outputs[0], output.inputs['Surface'])
    material.diffuse_color = (*rgb, 1.0)
    return material


def _object(name, bm, material, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location, obj.rotation_euler, obj.scale = location, rotation, scale
    return obj


def _wall(name, cuts, material, location, rotation):
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=cuts, y_segments=cuts, size=1.0)
    return _object(name, bm, material, location, rotation)


def _box(name, cuts, material, location, size, turn):
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    if cuts > 1:
        bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=cuts - 1, use_grid_fill=True)
    return _object(name, bm, material, location, (0.0, 0.0, turn), size)


def cornell_box(light='AREA', cuts=16):
    """Build the box in the current scene: (its meshes, the light object or the panel).
    ``light``: 'AREA' (a square area light under the ceiling) or 'EMISSIVE' (an emissive
    panel there, of the same power); walls are ``cuts`` x ``cuts`` grids."""
    white, red, green = _material("White", WHITE), _material("Red", RED), _material("Green", GREEN)
    meshes = [
        _wall("Floor", cuts, white, (0, 0, 0), (0, 0, 0)),
        _wall("Ceiling", cuts, white, (0, 0, 2), (math.pi, 0, 0)),
        _wall("Back", cuts, white, (0, 1, 1), (math.pi / 2, 0, 0)),
        _wall("Left", cuts, red, (-1, 0, 1), (0, math.pi / 2, 0)),
        _wall("Right", cuts, green, (1, 0, 1), (0, -math.pi / 2, 0)),
        _box("Tall Box", max(1, cuts // 4), white, (-0.35, 0.3, 0.6), (0.6, 0.6, 1.2), math.radians(18)),
        _box("Short Box", max(1, cuts // 4), white, (0.35, -0.3, 0.3), (0.6, 0.6, 0.6), math.radians(-17)),
    ]
    if light == 'AREA':
        data = bpy.data.lights.new("Ceiling Light", 'AREA')
        data.size, data.energy = PANEL, LIGHT_POWER
        source = bpy.data.objects.new("Ceiling Light", data)
        bpy.context.scene.collection.objects.link(source)
        source.location = (0.0, 0.0, 1.98)   # facing down (-Z)
    else:
        # A Lambertian panel of area A and radiance L sends pi A L watts; Blender's area light of
        # P watts has a radiance of P / (pi A) / pi... matched here by Cycles' own convention.
        strength = LIGHT_POWER / (math.pi * PANEL * PANEL) / math.pi
        bm = bmesh.new()
        bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=PANEL / 2)
        source = _object("Ceiling Panel", bm, _material("Lamp", (1.0, 1.0, 1.0), strength), (0.0, 0.0, 1.98),
                         (math.pi, 0, 0))
    bpy.context.view_layer.update()
    return meshes, source
