# SPDX-License-Identifier: GPL-3.0-or-later
"""Scene builders and readers shared by the bpy tests."""

import contextlib
import math

import bmesh

import bpy
import numpy as np
from mathutils import Vector


def add_sphere(name="Sphere", location=(0.0, 0.0, 0.0), segments=32, rings=16, radius=1.0):
    mesh = bpy.data.meshes.new(name)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=radius)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    obj.location = location
    bpy.context.view_layer.update()
    return obj


def cycles_stage(scene, world=None):
    """The scene set up for Cycles' bakes (CPU) and for baking with shadows; ``world`` its world."""
    scene.lambert_bake.shadows = True
    scene.world = world
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'


def add_light(kind, name=None, location=(0.0, 0.0, 0.0), target=None, **properties):
    """A light object; ``target`` aims its -Z axis at a point."""
    data = bpy.data.lights.new(name or kind.title(), kind)
    # Hard unless asked: the analytic formulas are those of a point and of a sun of angle 0.
    if hasattr(data, 'shadow_soft_size'):
        data.shadow_soft_size = 0.0
    if kind == 'SUN':
        data.angle = 0.0
    for key, value in properties.items():
        setattr(data, key, value)
    obj = bpy.data.objects.new(data.name, data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    if target is not None:
        obj.rotation_euler = (Vector(target) - Vector(location)).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.view_layer.update()
    return obj


def geometry_nodes(obj, build):
    """A Geometry Nodes modifier on ``obj`` whose tree ``build(tree, group input, group output)`` fills."""
    tree = bpy.data.node_groups.new(f"{obj.name} Nodes", 'GeometryNodeTree')
    tree.interface.new_socket("Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
    tree.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    build(tree, tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput'))
    obj.modifiers.new("Nodes", 'NODES').node_group = tree
    return tree


def select_only(*objects):
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    if objects:
        bpy.context.view_layer.objects.active = objects[0]


def read_colors(mesh, name):
    attribute = mesh.color_attributes[name]
    values = np.empty(len(attribute.data) * 4, np.float32)
    attribute.data.foreach_get('color', values)
    return values.reshape(-1, 4)


def world_vertices(obj, domain='POINT', with_faces=False):
    """World positions and unit normals of the evaluated mesh, (N, 3) float64, from mathutils;
    ``with_faces``: and each face corner's face normal."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.data
    matrix = evaluated.matrix_world
    normal_matrix = matrix.to_3x3().inverted_safe().transposed()
    if domain == 'POINT':
        pairs = [(v.co, v.normal) for v in mesh.vertices]
    else:
        pairs = [(mesh.vertices[loop.vertex_index].co, mesh.corner_normals[loop.index].vector)
                 for loop in mesh.loops]
    positions = np.array([tuple(matrix @ co) for co, _ in pairs])
    normals = np.array([tuple((normal_matrix @ n).normalized()) for _, n in pairs])
    if not with_faces:
        return positions, normals
    faces = np.array([tuple(polygon.normal) for polygon in mesh.polygons for _ in range(polygon.loop_total)])
    corner_normals = np.array([tuple(normal.vector) for normal in mesh.corner_normals])
    # A face within 5 degrees of its corner's normal counts as it (docs/accuracy.md).
    faces = np.where((np.sum(faces * corner_normals, axis=1) > math.cos(math.radians(5.0)))[:, None], corner_normals,
                     faces)
    faces = np.array([tuple((normal_matrix @ Vector(face)).normalized()) for face in faces])
    return positions, normals, faces


def cycles_vertices(obj, light):
    """A vertex bake as Cycles bakes it: ``light(positions, normals, faces)`` (world space, (E, 3)
    each, E elements' light (E, 3) back) at each face corner by its own normal, ``faces`` its
    face's normal (no hard light from below it), averaged at each vertex."""
    positions, normals, faces = world_vertices(obj, 'CORNER', with_faces=True)
    values = light(positions, normals, faces)
    corners = [loop.vertex_index for loop in obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.loops]
    count = len(obj.data.vertices)
    sums = np.stack([np.bincount(corners, weights=values[:, axis], minlength=count) for axis in range(3)], axis=1)
    return sums / np.bincount(corners, minlength=count)[:, None]


def analytic_point(positions, normals, location, power, color=(1.0, 1.0, 1.0), faces=None):
    """power * cos / (4 pi^2 d^2): a point light of radius 0 in Cycles' units; none from
    below ``faces`` (the elements' face normals) when given."""
    r = np.asarray(location, dtype=np.float64) - positions
    d2 = np.sum(r * r, axis=1)
    cos = np.maximum(np.sum(normals * r, axis=1) / np.sqrt(d2), 0.0)
    if faces is not None:
        cos = cos * (np.sum(faces * r, axis=1) > 0.0)
    return (power * cos / (4.0 * math.pi ** 2 * d2))[:, None] * np.asarray(color)


def analytic_spot(positions, normals, spot, color=(1.0, 1.0, 1.0), faces=None):
    """A point light's value times Cycles' smoothstep cone, for a spot object of unit scale."""
    location = np.array(spot.matrix_world.translation)
    beam = -np.array(spot.matrix_world.to_3x3().col[2])
    beam /= np.linalg.norm(beam)
    r = location - positions
    cos_cone = -(r @ beam) / np.linalg.norm(r, axis=1)
    cos_half = math.cos(spot.data.spot_size / 2.0)
    t = np.clip((cos_cone - cos_half) / ((1.0 - cos_half) * spot.data.spot_blend), 0.0, 1.0)
    return analytic_point(positions, normals, location, spot.data.energy, color, faces) * \
        (t * t * (3.0 - 2.0 * t))[:, None]


def analytic_sun(normals, direction_to_light, strength, color=(1.0, 1.0, 1.0), faces=None):
    d = np.asarray(direction_to_light, dtype=np.float64)
    d = d / np.linalg.norm(d)
    cos = np.maximum(normals @ d, 0.0) * (1.0 if faces is None else faces @ d > 0.0)
    return (strength * cos / math.pi)[:, None] * np.asarray(color)


def set_method_list(scene, entries):
    """Make the scene's comparison list exactly ``entries``: (method, table size) pairs."""
    settings = scene.lambert_bake
    settings.compare_methods_filled = True
    settings.compare_methods.clear()
    for method, size in entries:
        item = settings.compare_methods.add()
        item.method, item.table_size = method, size


def cycles_bake(obj, lights, samples=None, domain='POINT'):
    """Cycles' direct diffuse light (RGB, float64) at each of ``obj``'s vertices or face
    corners, one light at a time, summed: Cycles picks one light per sample."""
    total = 0.0
    for light in lights:
        for other in lights:
            other.hide_render = other is not light
        total = total + _cycles_colors(obj, samples, domain, type='DIFFUSE', pass_filter={'DIRECT'})
    for light in lights:
        light.hide_render = False
    return total


def cycles_bake_world(obj, samples, bake_type='DIFFUSE', domain='POINT'):
    """Cycles' direct diffuse light from the world alone (every light hidden), or its AO
    bake (``bake_type`` 'AO'), RGB float64 per element."""
    lights = [light for light in bpy.context.scene.objects if light.type == 'LIGHT' and not light.hide_render]
    for light in lights:
        light.hide_render = True
    options = {'pass_filter': {'DIRECT'}} if bake_type == 'DIFFUSE' else {}
    try:
        return _cycles_colors(obj, samples, domain, type=bake_type, **options)
    finally:
        for light in lights:
            light.hide_render = False


def _cycles_colors(obj, samples, domain, **bake_options):
    # Every sample taken: with adaptive sampling (Cycles' default) a bake stops early where
    # it guesses it has converged, and a reference at 1,024 samples has the noise of 64-300.
    bpy.context.scene.cycles.use_adaptive_sampling = False
    if samples is not None:
        bpy.context.scene.cycles.samples = samples
    mesh = obj.data
    if "Cycles" in mesh.color_attributes:
        mesh.color_attributes.remove(mesh.color_attributes["Cycles"])
    mesh.color_attributes.active_color = mesh.color_attributes.new("Cycles", 'FLOAT_COLOR', domain)
    select_only(obj)
    bpy.ops.object.bake(target='VERTEX_COLORS', **bake_options)
    return read_colors(mesh, "Cycles")[:, :3].astype(np.float64)


@contextlib.contextmanager
def live_session(obj):
    """Live relighting on `obj` for the block's length."""
    from lambert_bake.engine import LIVE
    select_only(obj)
    assert bpy.ops.lambert_bake.live_toggle() == {'FINISHED'}
    try:
        yield LIVE
    finally:
        LIVE.stop()
        LIVE.rates.clear()


def relight():
    """A redraw's evaluation, then the timer's re-bake."""
    from lambert_bake.engine.bake import live
    bpy.context.evaluated_depsgraph_get()
    assert live.LIVE.pending
    live.run_pending()


def diffuse_material(name, rgb, shader='ShaderNodeBsdfDiffuse'):
    """A material whose surface is one ``shader`` node (Diffuse, Principled BSDF or Emission)
    of colour ``rgb``; returns (material, the shader node)."""
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    output, node = tree.nodes.new('ShaderNodeOutputMaterial'), tree.nodes.new(shader)
    node.inputs['Base Color' if shader == 'ShaderNodeBsdfPrincipled' else 'Color'].default_value = (*rgb, 1.0)
    tree.links.new(node.outputs[0], output.inputs['Surface'])
    return material, node


def add_grid(name, size, cuts, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), material=None):
    """A square grid ``size`` wide of ``cuts`` x ``cuts`` faces, facing +Z before its rotation."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=cuts, y_segments=cuts, size=size / 2.0, calc_uvs=True)
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location, obj.rotation_euler = location, rotation
    if material is not None:
        mesh.materials.append(material)
    bpy.context.view_layer.update()
    return obj


def cycles_bake_bounced(obj, samples, bounces, domain='POINT'):
    """Cycles' diffuse light, direct and ``bounces`` times bounced (no Color pass), RGB float64
    per element."""
    cycles = bpy.context.scene.cycles
    cycles.max_bounces = cycles.diffuse_bounces = bounces
    return _cycles_colors(obj, samples, domain, type='DIFFUSE', pass_filter={'DIRECT', 'INDIRECT'})
