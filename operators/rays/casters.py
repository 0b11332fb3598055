# SPDX-License-Identifier: GPL-3.0-or-later
"""The casters: every mesh a Cycles render of the view layer shows, as triangles in a frame.

Those are the meshes (and curves, text, surfaces, as Blender meshes them) enabled for renders
in collections enabled for renders and not excluded, instanced or not, hidden in the
viewport or not, with their modifiers, except objects whose Shadow ray visibility is off
(``Object.visible_shadow``, Cycles' own switch; the side-by-side layout's copies and labels
have it off).  Their triangles are Blender's own triangulation, in world space through float64,
then in the bake's frame; a caster of more than ``GROUP`` vertices is Blender's own copy,
moved into the frame by one float32 matrix (the float64 product of the frame and its own).
"""

import bpy
from mathutils import Matrix
import numpy as np

from ..baking.geometry_cache import CASTING
from ..baking.scene import collection_render_objects, render_enabled_objects

GROUP = 1 << 20   # caster vertices gathered through numpy into one temporary mesh


def caster_instances(view_layer, depsgraph, blockers=None):
    """(evaluated object, world matrix) of every caster, in the depsgraph's order; only those
    ``blockers`` (a light's shadow linking, by the object's name) links, when given."""
    enabled = render_enabled_objects(view_layer.layer_collection)
    found, seen = [], set()
    for instance in depsgraph.object_instances:
        obj = instance.object
        original = obj.original
        if obj.type not in CASTING or not original.visible_shadow or not _blocks(blockers, original):
            continue
        if instance.is_instance:
            instancer = instance.parent.original
            if instancer not in enabled or original not in collection_render_objects(instancer.instance_collection):
                continue
        elif original not in enabled:
            continue
        else:
            seen.add(original)
        # An instance's object is Blender's one temporary, valid only during this iteration.
        kept = original.evaluated_get(depsgraph) if instance.is_instance else obj
        found.append((kept, np.array(instance.matrix_world, np.float64)))
    # Hidden in the viewport, still in renders: what the depsgraph has of them.
    for original in sorted(enabled - seen, key=lambda obj: obj.name):
        if original.type in CASTING and original.visible_shadow and _blocks(blockers, original):
            obj = original.evaluated_get(depsgraph)
            found.append((obj, np.array(obj.matrix_world, np.float64)))
    return found


def _blocks(blockers, original):
    return blockers is None or blockers.links(original.name_full)


def caster_meshes(instances, frame, new_mesh):
    """The casters as temporary meshes in ``frame``, yielded one by one.

    Mesh casters are gathered through numpy into meshes of up to ``GROUP`` vertices; a larger
    one is copied and moved into the frame by Blender itself.  So numpy's temporaries stay
    bounded by ``GROUP``, whatever the meshes' size (curves and text, whose vertices are known
    only once meshed, join the group they come to).  ``new_mesh(positions, triangles)`` makes a mesh.
    Yields (mesh, low, high): its bounding box in the frame (a larger caster's from its
    bounding box).
    """
    group, size = [], 0
    for obj, matrix in instances:
        count = len(obj.data.vertices) if obj.type == 'MESH' else 0
        if count > GROUP:
            yield _moved_copy(obj, matrix, frame)
            continue
        if group and size + count > GROUP:
            yield _gathered(group, frame, new_mesh)
            group, size = [], 0
        group.append((obj, matrix))
        size += count
    if group:
        yield _gathered(group, frame, new_mesh)


def _gathered(instances, frame, new_mesh):
    positions, triangles = caster_triangles(instances, frame)
    if not len(triangles):
        return None, None, None
    return new_mesh(positions, triangles), positions.min(axis=0), positions.max(axis=0)


def _moved_copy(obj, matrix, frame):
    """Blender's copy of a large mesh caster, moved into the frame in place (float32 there,
    from the float64 product of the frame and the object's matrix)."""
    mesh = bpy.data.meshes.new_from_object(obj)
    linear, translation, _ = frame.transform(matrix)
    moved = np.identity(4)
    moved[:3, :3], moved[:3, 3:] = linear, translation
    mesh.transform(Matrix(moved.tolist()))
    corners = _in_frame(obj.bound_box, matrix, frame)
    return mesh, corners.min(axis=0), corners.max(axis=0)


def _in_frame(points, matrix, frame):
    """Object-space points (n, 3) in the frame, through world space in float64."""
    return frame.point(np.asarray(points, np.float64) @ matrix[:3, :3].T + matrix[:3, 3])


def caster_triangles(instances, frame):
    """(positions (V, 3) float32, triangles (T, 3) int32) of the casters, in ``frame``."""
    positions, triangles, offset = [], [], 0
    for obj, matrix in instances:
        mesh, temporary = (obj.data, False) if obj.type == 'MESH' else (_meshed(obj), True)
        try:
            if mesh is None or not len(mesh.polygons):
                continue
            co = np.empty(len(mesh.vertices) * 3, np.float32)
            mesh.attributes['position'].data.foreach_get('vector', co)
            mesh.calc_loop_triangles()
            corners = np.empty(len(mesh.loop_triangles) * 3, np.int32)
            mesh.loop_triangles.foreach_get('vertices', corners)
        finally:
            if temporary:
                obj.to_mesh_clear()
        co = co.reshape(-1, 3)
        co[:] = _in_frame(co, matrix, frame)
        corners += offset
        positions.append(co)
        triangles.append(corners.reshape(-1, 3))
        offset += len(co)
    if not positions:
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32)
    if len(positions) == 1:
        return positions[0], triangles[0]
    return np.concatenate(positions), np.concatenate(triangles)


def _meshed(obj):
    try:
        return obj.to_mesh()
    except RuntimeError:
        return None
