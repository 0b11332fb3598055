# SPDX-License-Identifier: GPL-3.0-or-later
"""Scene to arrays: the lights as kernel ``Light`` records, meshes as world-space arrays."""

import math

import numpy as np

from ...kernels.geometry import MeshPiece
from ...kernels.lights import LIGHT_KINDS, Light
from .errors import BakeError


def scene_lights(view_layer, depsgraph, names=None):
    """Every light object visible in the view layer and enabled for render, in world space;
    only those called ``names`` when given."""
    lights = []
    for obj in view_layer.objects:
        if obj.type != 'LIGHT' or obj.hide_render or not obj.visible_get(view_layer=view_layer):
            continue
        if names is not None and obj.name not in names:
            continue
        evaluated = obj.evaluated_get(depsgraph)
        if evaluated.data.type in LIGHT_KINDS:
            lights.append(_light_record(obj.name, evaluated.data, np.array(evaluated.matrix_world)))
    return lights


def _light_record(name, data, matrix):
    kind = data.type
    power = data.energy * 2.0 ** getattr(data, 'exposure', 0.0)
    if not getattr(data, 'normalize', True):
        power *= _unnormalized_area(data, matrix)
    color = np.array(data.color, dtype=np.float64)
    if getattr(data, 'use_temperature', False):
        color = color * np.array(data.temperature_color, dtype=np.float64)
    spot = dict(spot_size=data.spot_size, spot_blend=data.spot_blend) if kind == 'SPOT' else {}
    try:
        return Light(name=name, kind=kind, rgb=tuple(color * power), position=tuple(matrix[:3, 3]),
                     axes=tuple(map(tuple, matrix[:3, :3])), **spot)
    except ValueError as error:
        raise BakeError(str(error)) from None


def _unnormalized_area(data, matrix):
    """The area Cycles multiplies a light's power by when Normalize is off (Blender 5.x)."""
    if data.type in ('POINT', 'SPOT'):
        radius = data.shadow_soft_size
        return 4.0 * math.pi * radius * radius if radius > 0.0 else 4.0
    if data.type == 'SUN':
        half_angle = data.angle / 2.0
        return math.pi * math.sin(half_angle) ** 2 if half_angle > 0.0 else 1.0
    size_y = data.size_y if data.shape in ('RECTANGLE', 'ELLIPSE') else data.size
    area = (np.linalg.norm(matrix[:3, 0]) * data.size) * (np.linalg.norm(matrix[:3, 1]) * size_y)
    return area * (math.pi / 4.0 if data.shape in ('DISK', 'ELLIPSE') else 1.0)


def evaluated_mesh(obj, depsgraph):
    """The object and mesh after modifiers and shape keys, and the topology they share;
    an error when the modifiers change it."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.data
    shape = topology(mesh)
    if shape != topology(obj.data):
        raise BakeError(
            f"Object '{obj.name}': its modifiers change the topology ({len(obj.data.vertices):,} vertices "
            f"before, {len(mesh.vertices):,} after), so the colors cannot be stored on its mesh; "
            f"apply or disable those modifiers")
    return evaluated, mesh, shape


def topology(mesh):
    return len(mesh.vertices), len(mesh.edges), len(mesh.polygons), len(mesh.loops)


def read_piece(evaluated, mesh, domain, positions):
    """The mesh's POINT or CORNER normals as Blender stores them, with its ``positions``
    (already read), in a MeshPiece.

    Each array is read once: reading normals makes Blender compute them when they are
    not cached, and writing a color attribute drops that cache.
    """
    if domain == 'POINT':
        normals = read_array(mesh.vertex_normals, 'vector', len(mesh.vertices), 3, np.float32)
        return MeshPiece(positions, normals, np.array(evaluated.matrix_world))
    normals = read_array(mesh.corner_normals, 'vector', len(mesh.loops), 3, np.float32)
    corner_vertices = read_array(mesh.attributes['.corner_vert'].data, 'value', len(mesh.loops), 1, np.int32)
    return MeshPiece(positions, normals, np.array(evaluated.matrix_world), corner_vertices)


def read_array(collection, name, count, width, dtype):
    """``collection.foreach_get(name)`` into a new (count, width) array, or (count,) for width 1."""
    buffer = np.empty(count * width, dtype)
    collection.foreach_get(name, buffer)
    return buffer.reshape(count, width) if width > 1 else buffer
