# SPDX-License-Identifier: GPL-3.0-or-later
"""Scene to arrays: the lights Cycles renders as kernel ``Light`` records, meshes as pieces."""

import math

import bpy
import numpy as np

from ...kernels.errors import InputError
from ...kernels.geometry import MeshPiece, corner_groups, corners_are_vertices, leaning_faces
from ...kernels.lights import LIGHT_KINDS, Light, LightLinks
from ..errors import BakeError, Message

LAYOUT_TAG = "lambert_bake_layout"   # a side-by-side layout's copies and labels: not the user's meshes


def scene_lights(view, names, warnings):
    """The lights a Cycles render of the view uses (a ``rendered.SceneView``), in world space;
    only those called ``names`` (a light object's name, or its instancer's) when given.

    Those are the lights the render's depsgraph holds, at any depth of instancing, with
    their switches as Cycles reads them: no light where Diffuse ray visibility is off, no
    shadow where Cast Shadow is off, portals none; a node tree's constant Emission colour
    and strength (``light_emission``).  A light named that the render does not hold, or
    that gives no light, is named in ``warnings``.
    """
    lights, found = [], set()
    for instance in view.depsgraph.object_instances:
        if instance.object.type != 'LIGHT':
            continue
        light = instance.object.original
        instancer = instance.parent.original if instance.is_instance else None
        if names is not None and light.name not in names and (instancer is None or instancer.name not in names):
            continue
        found |= {light.name, instancer.name if instancer else light.name}
        name = light.name if instancer is None else Message("{light} (instanced by {instancer})", light=light.name,
                                                             instancer=instancer.name)
        data = instance.object.data
        matrix = view.placed(instance)
        if not light.visible_diffuse:
            warnings.append(Message("Light '{name}': its Diffuse ray visibility is off, so it gives no light, as in "
                                    "Cycles", name=name))
        elif data.type in LIGHT_KINDS and not _portal(data) and _shines(name, data, matrix, warnings):
            lights.append(_light_record(name, data, matrix, light, warnings))
    for name in sorted(set(names or ()) - found):
        warnings.append(Message("Light '{name}' gives no light in a render: it is disabled for renders, or in a "
                                "collection disabled for renders or excluded from the view layer", name=name))
    return sorted(lights, key=lambda light: light.name)   # a fixed order: the same sum every time


# The axes (of the light object's world matrix) a light needs, and what it is without one.
_AXES_NEEDED = {'SUN': ((2,), Message("its scale leaves it no direction")),
                'SPOT': ((0, 1, 2), Message("its scale flattens its cone")),
                'AREA': ((0, 1, 2), Message("its scale leaves it no area")), 'POINT': ((), "")}


def _shines(name, data, matrix, warnings):
    """Whether the light's transform lets it shine: a sun scaled to 0 along Z, a spot or area
    light along any axis, gives no light in Cycles (a warning says so); a point light's scale
    changes nothing."""
    axes, why = _AXES_NEEDED[data.type]
    if all(np.linalg.norm(matrix[:3, axis]) > 0.0 for axis in axes):
        return True
    warnings.append(Message("Light '{name}': {why}, so it gives no light, as in Cycles", name=name, why=why))
    return False


def _portal(data):
    """An area light that is Cycles' portal guides the world's light and gives none itself
    (Cycles' settings are on the original: an evaluated copy does not carry them)."""
    return data.type == 'AREA' and getattr(getattr(data.original, 'cycles', None), 'is_portal', False)


def light_emission(data, name, warnings):
    """What a light's node tree multiplies its colour and power by, as Cycles renders it: an
    Emission node's constant colour times strength; nothing linked (or a muted link or node),
    no light.  Any other node is not read (a warning names it) and the light bakes without
    its nodes."""
    data = data.original   # its tree as edited: an evaluated copy may predate the last edit
    if not uses_nodes(data):
        return np.ones(3)
    tree = data.node_tree
    outputs = [node for node in tree.nodes if node.bl_idname == 'ShaderNodeOutputLight'
               and node.target in ('ALL', 'CYCLES')]
    output = next((node for node in outputs if node.is_active_output), outputs[0] if outputs else None)
    if output is None or not output.inputs['Surface'].is_linked:
        return np.zeros(3)
    link = output.inputs['Surface'].links[0]
    node = link.from_node
    if link.is_muted or node.mute:   # as nothing linked, in Cycles
        return np.zeros(3)
    linked = next((socket for socket in node.inputs if socket.is_linked), None)
    if node.bl_idname == 'ShaderNodeEmission' and linked is None:
        return np.array(node.inputs['Color'].default_value[:3], np.float64) * node.inputs['Strength'].default_value
    culprit = linked.links[0].from_node if node.bl_idname == 'ShaderNodeEmission' and linked else node
    warnings.append(Message("Light '{name}': its {node} node is not read by Lambert Bake, which bakes the light "
                            "without its nodes; use an Emission node with a constant Color and Strength", name=name,
                            node=culprit.name))
    return np.ones(3)


def uses_nodes(datablock):
    """Whether a render uses a light's or world's node tree: Blender 5 always does."""
    return datablock.node_tree is not None and (bpy.app.version >= (5, 0, 0) or datablock.use_nodes)


def view_layer_meshes(view_layer):
    """Every mesh object of the view layer, hidden or not, but a side-by-side layout's copies
    (Bake All, and ``--objects all``)."""
    return [obj for obj in view_layer.objects if obj.type == 'MESH' and not is_layout(obj)]


def is_layout(obj):
    """Whether ``obj`` is one of a side-by-side layout's own copies or labels: tagged with its
    own name (a user's duplicate of one, named anew, is the user's)."""
    return obj.get(LAYOUT_TAG) == obj.name


def light_links(collection):
    """A light- or shadow-linking collection as LightLinks of object names (None: no linking,
    and so an empty collection, which Cycles reads as none).
    Its objects and its child collections' objects (theirs too, all the way down) take the
    state of their entry, Include or Exclude (the entries are in the order of the objects and
    the children)."""
    if collection is None or not collection.all_objects:
        return None
    states = {'INCLUDE': set(), 'EXCLUDE': set()}
    for obj, entry in zip(collection.objects, collection.collection_objects):
        states[entry.light_linking.link_state].add(obj.name_full)
    for child, entry in zip(collection.children, collection.collection_children):
        states[entry.light_linking.link_state].update(obj.name_full for obj in child.all_objects)
    return LightLinks(frozenset(states['INCLUDE']), frozenset(states['EXCLUDE']))


def _links(obj):
    """(receivers, blockers) of a light object's light linking."""
    linking = obj.light_linking
    return light_links(linking.receiver_collection), light_links(linking.blocker_collection)


def _light_record(name, data, matrix, obj, warnings):
    kind = data.type
    power = data.energy * 2.0 ** getattr(data, 'exposure', 0.0)
    if not getattr(data, 'normalize', True):
        power *= _unnormalized_area(data, matrix)
    color = np.array(data.color, dtype=np.float64) * light_emission(data, name, warnings)
    if getattr(data, 'use_temperature', False):
        color = color * np.array(data.temperature_color, dtype=np.float64)
    try:
        receivers, blockers = _links(obj)
        return Light(name=name, kind=kind, rgb=tuple(color * power), position=tuple(matrix[:3, 3]),
                     axes=tuple(map(tuple, matrix[:3, :3])), receivers=receivers, blockers=blockers,
                     shadow=data.use_shadow, **_shape(data))
    except InputError as error:
        raise BakeError.of(error) from None


def _shape(data):
    """The light's shape as the kernel's Light takes it: cone, radius, angle or area."""
    if data.type == 'SUN':
        return {'angle': data.angle}
    if data.type == 'AREA':
        size_y = data.size_y if data.shape in ('RECTANGLE', 'ELLIPSE') else data.size
        return {'shape': data.shape, 'size': (data.size, size_y), 'spread': data.spread}
    shape = {'radius': data.shadow_soft_size, 'soft_falloff': getattr(data, 'use_soft_falloff', True)}
    if data.type == 'SPOT':
        shape.update(spot_size=data.spot_size, spot_blend=data.spot_blend)
    return shape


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


# Modifier types that keep a mesh's topology: they move vertices or set data on them.
TOPOLOGY_KEEPING = {'ARMATURE', 'CAST', 'CLOTH', 'COLLISION', 'CORRECTIVE_SMOOTH', 'CURVE', 'DATA_TRANSFER', 'DISPLACE',
                    'HOOK', 'LAPLACIANDEFORM', 'LAPLACIANSMOOTH', 'LATTICE', 'MESH_CACHE', 'MESH_DEFORM',
                    'MESH_SEQUENCE_CACHE', 'NORMAL_EDIT', 'SHRINKWRAP', 'SIMPLE_DEFORM', 'SMOOTH', 'SOFT_BODY',
                    'SURFACE_DEFORM', 'UV_PROJECT', 'UV_WARP', 'VERTEX_WEIGHT_EDIT', 'VERTEX_WEIGHT_MIX',
                    'VERTEX_WEIGHT_PROXIMITY', 'WARP', 'WAVE', 'WEIGHTED_NORMAL'}


def evaluated_mesh(obj, depsgraph, topology_modifiers='BEFORE', warnings=None):
    """The object and mesh after modifiers and shape keys, and the topology they share.

    When the modifiers change the topology, the colors cannot be stored as they are
    evaluated: with ``topology_modifiers`` 'BEFORE', the mesh as it is before its modifiers
    is baked (in the object's place, a warning added to ``warnings``); with 'REFUSE', an error.
    """
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.data
    shape, base = topology(mesh), topology(obj.data)
    if shape == base:
        return evaluated, mesh, shape
    changing = [f"{modifier.name} ({modifier.type.title().replace('_', ' ')})" for modifier in obj.modifiers
                if modifier.show_render and modifier.type not in TOPOLOGY_KEEPING]
    named = ', '.join(changing) if changing else Message("its modifiers")
    if topology_modifiers == 'REFUSE':
        raise BakeError("Object '{name}': its modifiers change the topology ({before:,} vertices before, {after:,} "
                        "after: {named}), so the colors cannot be stored on its mesh; apply or disable those "
                        "modifiers, or bake before them", name=obj.name, before=len(obj.data.vertices),
                        after=len(mesh.vertices), named=named)
    warnings.append(Message("Object '{name}': {named} change the topology, so its mesh is baked as it is before its "
                            "modifiers: Mirror and Array show the colors of the part that exists on every copy, "
                            "Subdivision those of its cage; shadows still come from the evaluated mesh",
                            name=obj.name, named=named))
    return evaluated, obj.data, base


def topology(mesh):
    return len(mesh.vertices), len(mesh.edges), len(mesh.polygons), len(mesh.loops)


def read_piece(evaluated, mesh, domain, positions):
    """The mesh's elements (vertices or face corners) with their normals as Blender stores
    them, and its ``positions`` (already read), in a MeshPiece.  A vertex bake's elements are
    groups of its corners where those differ at a vertex (``corner_groups``): its light is
    the mean of its corners', as Cycles bakes it.

    Each array is read once: reading normals makes Blender compute them when they are
    not cached, and writing a color attribute drops that cache.
    """
    matrix = np.array(evaluated.matrix_world)
    corner_vertices = (read_array(mesh.attributes['.corner_vert'].data, 'value', len(mesh.loops), 1, np.int32)
                       if len(mesh.loops) else np.zeros(0, np.int32))   # loose vertices: no corner attribute
    # Each face's normal from its positions: Blender 5.3's ``Mesh.polygon_normals`` holds others on a mesh with
    # custom normals (92 % of the Sponza's faces).
    faces = read_array(mesh.polygons, 'normal', len(mesh.polygons), 3, np.float32)
    sizes = read_array(mesh.polygons, 'loop_total', len(mesh.polygons), 1, np.int32)
    if domain == 'POINT':
        normals = read_array(mesh.vertex_normals, 'vector', len(mesh.vertices), 3, np.float32)
        if not _split(mesh) and corners_are_vertices(normals, corner_vertices, faces, sizes):
            return MeshPiece(positions, normals, matrix)
        corner_normals = read_array(mesh.corner_normals, 'vector', len(mesh.loops), 3, np.float32)
        leaning = leaning_faces(corner_normals, faces, sizes)
        groups = corner_groups(normals, corner_vertices, corner_normals,
                               corner_normals if leaning is None else leaning)
        if groups is None:
            return MeshPiece(positions, normals, matrix)
        vertices, normals, leaning, groups = groups
        return MeshPiece(positions, normals, matrix, vertices, leaning, groups)
    normals = read_array(mesh.corner_normals, 'vector', len(mesh.loops), 3, np.float32)
    return MeshPiece(positions, normals, matrix, corner_vertices, leaning_faces(normals, faces, sizes))


def _split(mesh):
    """Whether custom normals or sharp edges may turn a smooth face's corner from its vertex's
    normal (``corners_are_vertices`` then cannot tell from the faces alone)."""
    sharp_edges = mesh.attributes.get('sharp_edge')
    return mesh.has_custom_normals or (sharp_edges is not None and sharp_edges.domain == 'EDGE' and read_array(
        sharp_edges.data, 'value', len(sharp_edges.data), 1, bool).any())


def read_topology(mesh, piece):
    """What ``piece``'s start directions are found from (``kernels.geometry.start_direction_steps``): its faces'
    sizes for face corners, else its edges; ``mesh`` is its mesh."""
    if piece.element_vertices is not None:
        return read_array(mesh.polygons, 'loop_total', len(mesh.polygons), 1, np.int32)
    if not len(mesh.edges):   # loose vertices: Blender keeps no edge attribute
        return np.zeros((0, 2), np.int32)
    return read_array(mesh.attributes['.edge_verts'].data, 'value', len(mesh.edges), 2, np.int32)


def read_array(collection, name, count, width, dtype):
    """``collection.foreach_get(name)`` into a new (count, width) array, or (count,) for width 1."""
    buffer = np.empty(count * width, dtype)
    collection.foreach_get(name, buffer)
    return buffer.reshape(count, width) if width > 1 else buffer
