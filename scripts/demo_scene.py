# SPDX-License-Identifier: GPL-3.0-or-later
"""The built-in procedural demo scene: a few meshes, one light of each type, a camera.

Everything is made from Blender's primitives, so the scene needs no files.
"""

import math

import bpy
from mathutils import Vector

def _add(operator, name, location, **options):
    operator(location=location, **options)
    obj = bpy.context.active_object
    obj.name = obj.data.name = name
    return obj


def _light(kind, name, location, target, energy, color, **options):
    data = bpy.data.lights.new(name, kind)
    data.energy = energy
    data.color = color
    for key, value in options.items():
        setattr(data, key, value)
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    obj.rotation_euler = (Vector(target) - Vector(location)).to_track_quat('-Z', 'Y').to_euler()
    return obj


def _subdivide(obj, levels):
    modifier = obj.modifiers.new("Subdivision", 'SUBSURF')
    modifier.levels = modifier.render_levels = levels
    with bpy.context.temp_override(object=obj, active_object=obj):
        bpy.ops.object.modifier_apply(modifier=modifier.name)


def build_demo_scene():
    """Replace the open file with the demo scene; returns its mesh objects."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    ground = _add(bpy.ops.mesh.primitive_grid_add, "Ground", (0.0, 0.0, 0.0),
                  x_subdivisions=280, y_subdivisions=280, size=14.0)
    monkey = _add(bpy.ops.mesh.primitive_monkey_add, "Suzanne", (0.0, 0.0, 1.2), size=1.6)
    monkey.rotation_euler = (0.0, 0.0, math.radians(-20.0))
    _subdivide(monkey, 2)
    sphere = _add(bpy.ops.mesh.primitive_uv_sphere_add, "Sphere", (-2.6, 1.2, 1.0),
                  segments=64, ring_count=32, radius=1.0)
    torus = _add(bpy.ops.mesh.primitive_torus_add, "Torus", (2.7, 1.0, 0.45),
                 major_segments=96, minor_segments=32, major_radius=1.0, minor_radius=0.42)
    cube = _add(bpy.ops.mesh.primitive_cube_add, "Cube", (2.2, -2.0, 0.6), size=1.2)
    cube.rotation_euler = (0.0, 0.0, math.radians(30.0))
    for obj in (monkey, sphere, torus):
        obj.data.shade_smooth()

    # Hard lights, where the paper's methods compute the cosine; the area light is soft.
    _light('SUN', "Sun", (4.0, -4.0, 8.0), (0.0, 0.0, 0.0), 0.6, (1.0, 0.85, 0.7), angle=0.0)
    _light('POINT', "Point", (-4.0, -2.0, 2.5), (0.0, 0.0, 0.0), 300.0, (0.3, 0.5, 1.0),
           shadow_soft_size=0.0)
    _light('SPOT', "Spot", (3.0, 3.5, 5.0), (1.5, -0.5, 0.0), 700.0, (1.0, 0.3, 0.55),
           spot_size=math.radians(50.0), spot_blend=0.3, shadow_soft_size=0.0)
    _light('AREA', "Area", (-1.5, -4.5, 1.2), (0.0, 0.0, 1.0), 25.0, (0.45, 1.0, 0.4), size=0.5)

    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -11.0, 6.0)
    camera.rotation_euler = (Vector((0.0, 0.0, 0.8)) - camera.location).to_track_quat('-Z', 'Y').to_euler()
    camera.data.lens = 32.0
    scene.camera = camera
    scene.world = bpy.data.worlds.new("World")
    scene.world.color = (0.02, 0.02, 0.025)
    bpy.context.view_layer.update()
    return [ground, monkey, sphere, torus, cube]

