# SPDX-License-Identifier: GPL-3.0-or-later
"""The casters: every surface a Cycles render of the view layer shows, as triangles in a frame.
See docs/design.md."""

import bmesh
import bpy
from mathutils import Matrix
import numpy as np

from ...kernels.geometry import MAGNITUDE_LIMIT, MAX_MAGNITUDE, normal_matrix
from ..errors import Message
from ..scene.materials import corner_albedo, emits, slot_colours
from ..scene.rendered import adaptive_subdivision
from ..scene.objects import read_array

GROUP = 1 << 20   # caster vertices gathered through numpy into one temporary mesh
POINT_RADIUS = 0.01   # a point cloud's radius where it has none, as Cycles takes it
UNCAST = {'CURVES': Message("its hair curves cast no shadow"), 'VOLUME': Message("its volume casts no shadow")}


def caster_instances(view, blockers=None, warnings=None):
    """(object, world matrix float64, name) of every caster the render shows, in its order;
    only those ``blockers`` (a light's shadow linking, by the object's name) links, when
    given.  An instance's object is Blender's temporary: valid only until the next."""
    named = set()
    for instance in view.depsgraph.object_instances:
        obj = instance.object
        original = obj.original
        instancer = instance.parent.original if instance.is_instance else None
        if not (instance.show_self and original.visible_shadow and (instancer is None or instancer.visible_shadow)):
            continue
        if obj.type in UNCAST or _has_hair(obj, instance):
            _warn_once(warnings, named, original.name,
                       UNCAST.get(obj.type, Message("its hair particles cast no shadow")))
        if not instance.is_instance and adaptive_subdivision(original):
            _warn_once(warnings, named, original.name, Message("its adaptive subdivision, which Cycles dices at render "
                                                               "time, casts at its Subdivision's render level"))
        # Curves, text, surfaces and metaballs come again as the meshes they evaluate to: those cast.
        if obj.type in ('MESH', 'POINTCLOUD') and (blockers is None or blockers.links(original.name_full)):
            yield obj, view.placed(instance), original.name


def _has_hair(obj, instance):
    return instance.show_particles and any(system.settings.type == 'HAIR' and system.settings.render_type == 'PATH'
                                           for system in getattr(obj, 'particle_systems', ()))


def _warn_once(warnings, named, name, what):
    if warnings is not None and (name, what) not in named:
        named.add((name, what))
        warnings.append(Message("Object '{name}': {what} in Lambert Bake", name=name, what=what))


def caster_meshes(view, frame, new_mesh, blockers=None, warnings=None, surfaces=None):
    """The casters as temporary meshes in ``frame``, yielded one by one.

    Casters are gathered through numpy into meshes of up to ``GROUP`` vertices (a mesh
    instanced many times is read once); a larger mesh is copied and moved into the frame by
    Blender itself, so numpy's temporaries stay bounded by ``GROUP``, whatever the meshes'
    size.  ``new_mesh(positions, triangles)`` makes a mesh.  Yields (mesh, low,
    high): its bounding box in the frame (a larger caster's from its bounding box).
    ``surfaces``, a ``kernels.bounce.SurfaceParts``: every caster is gathered through numpy
    (bounced light reads its triangles), and each mesh's triangles are appended to it before
    its mesh is made.
    """
    group, size, read = [], 0, {}
    dropped, named, images = {}, set(), {}
    for obj, matrix, name in caster_instances(view, blockers, warnings):
        if surfaces is None and obj.type == 'MESH' and len(obj.data.vertices) > GROUP \
                and _finite_box(obj, matrix, frame):
            yield _moved_copy(obj, matrix, frame)
            continue
        colours = None if surfaces is None else slot_colours(obj, warnings, named, images)
        for positions, triangles, normals, corners, materials, closed in _object_triangles(obj, read,
                                                                                            surfaces is not None):
            if not len(triangles):
                continue
            framed, kept, box = _kept_triangles(positions, triangles, matrix, frame)
            if kept.sum() < len(triangles):
                dropped[name] = dropped.get(name, 0) + len(triangles) - int(kept.sum())
            if not kept.any():
                continue
            if group and size + len(framed) > GROUP:
                yield _gathered(group, new_mesh, surfaces)
                group, size = [], 0
            surface = None if surfaces is None else (
                _framed_normals(normals[kept], matrix),
                *_albedo(obj, corners[kept], materials[kept], colours, images, surfaces.textures),
                np.full(int(kept.sum()), closed))
            group.append((framed, triangles[kept], box, surface))
            size += len(framed)
    if group:
        yield _gathered(group, new_mesh, surfaces)
    for name, count in dropped.items():
        if warnings is not None:
            warnings.append(Message("Object '{name}': {count:,} of its triangles have a corner that is not finite or "
                                    "lies beyond {limit:g}, and cast no shadow", name=name, count=count,
                                    limit=MAX_MAGNITUDE))


def _object_triangles(obj, read, surfaces):
    """Pieces (positions (V, 3) float32, triangles (T, 3) int32, and with ``surfaces`` the
    triangles' corner normals (T, 3, 3), corners (T, 3) and material indices (T,), else None,
    and whether they close a volume) of an object in its own space, each of at most ``GROUP`` vertices, read once per geometry (``read``: by
    its data's address, for the instances of one mesh)."""
    key = obj.data.as_pointer()
    if key not in read:
        read[key] = _point_spheres(obj) if obj.type == 'POINTCLOUD' else [_mesh_triangles(obj.data, surfaces)]
    return read[key]


def _mesh_triangles(mesh, surfaces):
    if not len(mesh.polygons):
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32), None, None, None, False
    positions = read_array(mesh.attributes['position'].data, 'vector', len(mesh.vertices), 3, np.float32)
    mesh.calc_loop_triangles()
    count = len(mesh.loop_triangles)
    triangles = read_array(mesh.loop_triangles, 'vertices', count, 3, np.int32)
    if not surfaces:
        return positions, triangles, None, None, None, False
    corners = read_array(mesh.loop_triangles, 'loops', count, 3, np.int32)
    normals = read_array(mesh.corner_normals, 'vector', len(mesh.loops), 3, np.float32)[corners]
    return positions, triangles, normals, corners, read_array(mesh.loop_triangles, 'material_index', count, 1,
                                                              np.int32), _closed(triangles)


def _closed(triangles):
    """Whether triangles (T, 3) close a volume: each edge is two triangles'."""
    edges = np.sort(np.stack([triangles, np.roll(triangles, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    _, counts = np.unique(edges[:, 0].astype(np.int64) << 32 | edges[:, 1], return_counts=True)
    return bool((counts == 2).all())


def _albedo(obj, corners, materials, colours, images, textures):
    """(albedo (T, 3, 3) at the triangles' corners, each triangle's texture (T,) among
    ``textures`` (-1: none; images are added to it as met), its corners' UVs (T, 3, 2), the
    radiance (T, 3) it emits)."""
    emission = np.array([colour.emission for colour in colours], np.float32)[np.minimum(materials, len(colours) - 1)]
    if corners is None:   # a point cloud: its first material's colour, if a constant
        albedo = np.broadcast_to(np.float32(colours[0].rgb), (len(materials), 3, 3))
        return albedo, np.full(len(materials), -1, np.int32), np.zeros((len(materials), 3, 2), np.float32), emission
    albedo, imaged = corner_albedo(obj.data, corners, materials, colours)
    if imaged is None:
        return albedo, np.full(len(corners), -1, np.int32), np.zeros(corners.shape + (2,), np.float32), emission
    slots, uvs = imaged
    numbers = np.full(len(colours) + 1, -1, np.int32)
    for slot, colour in enumerate(colours):
        if colour.image is not None:
            known = next((number for number, pixels in enumerate(textures) if pixels is colour.image), None)
            if known is None:
                textures.append(colour.image)
                known = len(textures) - 1
            numbers[slot] = known
    return albedo, numbers[slots], uvs, emission


def emitting(view):
    """Whether a caster the render shows has a material that emits light."""
    named = {}
    return any(emits(obj, named) for obj, _, _ in caster_instances(view))


def _framed_normals(normals, matrix):
    """Object-space unit normals (T, 3, 3) in the frame (its scale changes no direction)."""
    moved = normals @ normal_matrix(matrix).T.astype(np.float32)
    return moved / np.maximum(np.linalg.norm(moved, axis=-1, keepdims=True), np.float32(1e-30))


def _point_spheres(obj):
    """A point cloud as Cycles renders it, each point a sphere of its radius: here an
    icosphere (80 triangles) with the sphere's area; in pieces of at most ``GROUP`` vertices."""
    cloud = obj.data
    count = len(cloud.points)
    centres = read_array(cloud.attributes['position'].data, 'vector', count, 3, np.float32) if count else \
        np.zeros((0, 3), np.float32)
    radius = cloud.attributes.get('radius')
    radii = read_array(radius.data, 'value', count, 1, np.float32) if radius is not None else \
        np.full(count, POINT_RADIUS, np.float32)
    corners, faces = _unit_icosphere()
    step = GROUP // len(corners)
    pieces = []
    for first in range(0, count, step):
        part = slice(first, first + step)
        positions = (centres[part, None, :] + radii[part, None, None] * corners[None]).reshape(-1, 3)
        spheres = np.arange(len(centres[part]), dtype=np.int32) * len(corners)
        triangles = (faces[None] + spheres[:, None, None]).reshape(-1, 3)
        normals = np.tile(corners[faces], (len(spheres), 1, 1)).astype(np.float32)   # a unit sphere's
        pieces.append((positions.astype(np.float32), triangles, normals, None, np.zeros(len(triangles), np.int32),
                       True))
    return pieces


_ICOSPHERE = []


def _unit_icosphere():
    """(corners (42, 3), triangles (80, 3)) of an icosphere whose area is the unit sphere's."""
    if not _ICOSPHERE:
        bm = bmesh.new()
        bmesh.ops.create_icosphere(bm, subdivisions=2, radius=1.0)
        bm.verts.ensure_lookup_table()
        corners = np.array([vert.co[:] for vert in bm.verts], np.float64)
        faces = np.array([[vert.index for vert in face.verts] for face in bm.faces], np.int32)
        bm.free()
        edges = corners[faces[:, 1:]] - corners[faces[:, :1]]
        area = 0.5 * np.linalg.norm(np.cross(edges[:, 0], edges[:, 1]), axis=1).sum()
        _ICOSPHERE.extend([corners * np.sqrt(4.0 * np.pi / area), faces])
    return _ICOSPHERE[0], _ICOSPHERE[1]


def _kept_triangles(positions, triangles, matrix, frame):
    """The positions in ``frame`` (float32), which triangles (T,) bool have all their corners
    finite there and within float32's safe range, and the box (low, high) of those corners."""
    framed = _in_frame(positions, matrix, frame)
    good = np.all(np.isfinite(framed), axis=1) & (np.abs(framed).max(axis=1) <= MAGNITUDE_LIMIT)
    if good.all():
        return framed.astype(np.float32), np.ones(len(triangles), bool), (framed.min(axis=0), framed.max(axis=0))
    kept = good[triangles].all(axis=1)
    used = np.zeros(len(framed), bool)
    used[triangles[kept]] = True
    box = (framed[used].min(axis=0), framed[used].max(axis=0)) if kept.any() else None
    return np.where(good[:, None], framed, 0.0).astype(np.float32), kept, box


def _gathered(group, new_mesh, surfaces):
    """One temporary mesh of the framed casters of ``group``, and its box; with its surfaces
    appended to ``surfaces`` when given."""
    positions = np.concatenate([framed for framed, _, _, _ in group])
    starts = np.cumsum([0] + [len(framed) for framed, _, _, _ in group])
    triangles = np.concatenate([kept + start for (_, kept, _, _), start in zip(group, starts)])
    lows, highs = zip(*(box for _, _, box, _ in group))
    if surfaces is not None:
        surfaces.append(positions[triangles], *(np.concatenate(arrays) for arrays in zip(*(
            surface for *_, surface in group))))
    return new_mesh(positions, triangles), np.min(lows, axis=0), np.max(highs, axis=0)


def _finite_box(obj, matrix, frame):
    corners = _in_frame(np.array(obj.bound_box, np.float64), matrix, frame)
    return np.all(np.isfinite(corners)) and np.abs(corners).max() <= MAGNITUDE_LIMIT


def _moved_copy(obj, matrix, frame):
    """Blender's copy of a large mesh caster, moved into the frame in place (float32 there,
    from the float64 product of the frame and the object's matrix)."""
    mesh = bpy.data.meshes.new_from_object(obj)
    linear, translation, _ = frame.transform(matrix)
    moved = np.identity(4)
    moved[:3, :3], moved[:3, 3:] = linear, translation
    mesh.transform(Matrix(moved.tolist()))
    corners = _in_frame(np.array(obj.bound_box, np.float64), matrix, frame)
    return mesh, corners.min(axis=0), corners.max(axis=0)


def _in_frame(points, matrix, frame):
    """Object-space points (n, 3) in the frame, through world space in float64."""
    with np.errstate(invalid='ignore', over='ignore'):
        return frame.point(np.asarray(points, np.float64) @ matrix[:3, :3].T + matrix[:3, 3])
