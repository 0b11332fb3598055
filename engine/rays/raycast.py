# SPDX-License-Identifier: GPL-3.0-or-later
"""The ray engine: rays cast against the casters by Blender's Geometry Nodes Raycast node, in
a temporary scene that leaves nothing behind.  See docs/design.md."""

import bpy
import numpy as np

from ...kernels.bounce import SurfaceParts
from ...kernels.rays import RAY_BATCH, finished
from ..scene.changes import CHANGES
from ..scene.rendered import TAG, alive, keep_temporary
from .casters import caster_meshes

PREFIX = ".LambertBake Rays"
DIRECTION, LENGTH, HIT = "ray_direction", "ray_length", "ray_hit"
# A caster corner's face number + 1 (as two floats of 12 bits, exact when interpolated) and
# its barycentric weights of the face's second and third corners; what a ray found there.
FACE, FOUND = "ray_face", "ray_found"
FACE_DIGITS = 4096
# A ray tree's triangles at most: one step, about 0.45 s to build on 2 cores; more trees
# cost each ray more (each tree finds its own nearest hit).
TREE_TRIANGLES = 3 << 19
SLAB_SAMPLES = 4096   # vertices whose positions place a big caster's slabs


def _socket(sockets, name):
    """The first enabled socket called ``name``: socket lists differ between Blender versions."""
    return next(socket for socket in sockets if socket.name == name and getattr(socket, 'enabled', True))


class RayEngine:
    """Rays against the casters of a render's view (``scene.rendered.SceneView``; those
    ``blockers``, a light's shadow linking, lets through; None: all), in ``frame``; a context
    manager that removes everything it made.  ``low`` and ``high``: the casters' bounding box
    in frame units.  Made while the view is read; cast any time after.  ``short_steps``: trees
    of at most ``TREE_TRIANGLES`` each, built a step apart (Esc is seen between), at some cost
    per ray; else one tree of every caster.  ``surfaces``: the casters' triangles are kept
    (``self.surfaces``, a ``kernels.bounce.CasterSurfaces``) and ``cast_faces`` says what rays hit."""

    def __init__(self, view, frame, blockers=None, warnings=None, short_steps=False, surfaces=False):
        self.frame = frame
        self._short_steps = short_steps
        self._made = []
        self._depsgraph = None
        self._probe = None
        self.surfaces = None
        self.face_rays = None
        try:
            self._build(view, frame, blockers, warnings, surfaces)
        except BaseException:
            self.close()
            raise

    def _keep(self, datablock):
        return keep_temporary(self._made, datablock)

    def _build(self, view, frame, blockers, warnings, surfaces):
        self.scene = self._keep(bpy.data.scenes.new(PREFIX))
        casters, lows, highs = [], [], []
        triangles = SurfaceParts() if surfaces else None
        # A surface mesh's faces are numbered after the meshes' before it (``caster_meshes``).
        new_mesh = (lambda positions, faces: _surface_mesh(positions, faces, triangles.size - len(faces))) \
            if surfaces else _triangle_mesh
        for mesh, low, high in caster_meshes(view, frame, new_mesh, blockers, warnings, triangles):
            if mesh is not None:
                casters.append(self._keep(bpy.data.objects.new(PREFIX + " Casters", self._keep(mesh))))
                lows.append(low)
                highs.append(high)
        self.casting = any(len(caster.data.polygons) for caster in casters)
        self.low, self.high = (np.min(lows, axis=0), np.max(highs, axis=0)) if casters else (None, None)
        for caster in casters:
            self.scene.collection.objects.link(caster)
        # The targets are not linked: each is evaluated with its tree, in ``tree_steps``.
        self._unbuilt = self._tree_targets(casters) if self.casting else []
        self.rays = self._keep(bpy.data.meshes.new(PREFIX))
        self.ray_object = self._keep(bpy.data.objects.new(PREFIX, self.rays))
        self.ray_object.modifiers.new("Raycast", 'NODES').node_group = self._keep(_raycast_tree(self._unbuilt))
        self._target_count = len(self._unbuilt)
        if surfaces:
            self.surfaces = triangles.joined()
            self.face_rays = self._keep(bpy.data.objects.new(PREFIX + " Faces",
                                                             self._keep(bpy.data.meshes.new(PREFIX + " Faces"))))
            self.face_rays.modifiers.new("Raycast", 'NODES').node_group = self._keep(_face_tree(self._unbuilt))

    def _tree_targets(self, casters):
        """Objects whose evaluated meshes hold the casters' triangles, about ``TREE_TRIANGLES``
        or fewer each (a big caster in slabs, small ones joined): a tree each; with long steps,
        one."""
        if not self._short_steps:
            return [self._target(casters)]
        targets, group, size = [], [], 0
        for caster in casters:
            for part, triangles in self._parts(caster):
                if group and size + triangles > TREE_TRIANGLES:
                    targets.append(self._target(group))
                    group, size = [], 0
                group.append(part)
                size += triangles
        if group:
            targets.append(self._target(group))
        return targets

    def _target(self, parts):
        return parts[0] if len(parts) == 1 else self._joined(parts)

    def _parts(self, caster):
        """(object, its triangles) of the parts of a caster: itself, or slabs of it across its
        longest axis with about as many triangles each."""
        mesh = caster.data
        triangles = len(mesh.loops) - 2 * len(mesh.polygons)
        count = -(-triangles // TREE_TRIANGLES)
        if count <= 1:
            return [(caster, triangles)]
        axis, bounds = _slab_bounds(mesh, count)
        return [(self._slab(caster, axis, low, high), triangles // count) for low, high in zip(bounds, bounds[1:])]

    def _slab(self, caster, axis, low, high):
        """An object whose evaluated mesh is the faces of ``caster`` whose centres lie from
        ``low`` to below ``high`` along ``axis``: each face in one slab."""
        slab = self._keep(bpy.data.objects.new(PREFIX + " Slab", self._keep(bpy.data.meshes.new(PREFIX + " Slab"))))
        slab.modifiers.new("Slab", 'NODES').node_group = self._keep(_slab_tree(caster, axis, low, high))
        return slab

    def _joined(self, casters):
        """An object whose evaluated mesh joins ``casters``: evaluated once, it keeps the
        Raycast node's tree between casts as a single caster mesh does."""
        joined = self._keep(bpy.data.objects.new(PREFIX + " Joined", self._keep(bpy.data.meshes.new(PREFIX + " Joined"))))
        joined.modifiers.new("Join", 'NODES').node_group = self._keep(_join_tree(casters))
        return joined

    def tree_steps(self):
        """Let Blender build the casters' ray trees, one target's a step, yielding before each
        and after the last (the first cast would build them all at once): each tree stays with
        its target's evaluated mesh, found there by the casts."""
        if not self._unbuilt:
            return
        while self._unbuilt:
            yield
            probe = self._keep(bpy.data.objects.new(PREFIX + " Tree", self._probe_mesh()))
            probe.modifiers.new("Raycast", 'NODES').node_group = self._keep(_raycast_tree([self._unbuilt.pop()]))
            self.scene.collection.objects.link(probe)
            self._evaluate()
        self.scene.collection.objects.link(self.ray_object)
        if self.face_rays is not None:
            self.scene.collection.objects.link(self.face_rays)
        yield   # and after the last: the first cast is a step apart

    def _probe_mesh(self):
        """One ray, of length 0 (the tree is built all the same), for ``tree_steps``."""
        if self._probe is None:
            self._probe = self._keep(bpy.data.meshes.new(PREFIX + " Tree"))
            self._probe.vertices.add(1)
        return self._probe

    def cast(self, origins, directions, lengths):
        """Hits (n,) bool of rays from ``origins`` along ``directions`` (n, 3) float32 for
        ``lengths`` (n,): a triangle at distance 0 is a hit, so start the rays off the surface."""
        hits = np.zeros(len(origins), bool)
        if not self.casting:
            return hits
        finished(self.tree_steps())
        for start in range(0, len(origins), RAY_BATCH):
            stop = min(start + RAY_BATCH, len(origins))
            _write(self.rays, origins[start:stop], directions[start:stop], lengths[start:stop])
            evaluated = self.ray_object.evaluated_get(self._evaluate()).data
            evaluated.attributes[HIT].data.foreach_get('value', hits[start:stop])
        return hits

    def cast_faces(self, origins, directions, lengths):
        """What rays (as ``cast``) hit first: (faces (n,) int32 of ``self.surfaces``, -1 where
        none, weights (n, 2) float32 of the face's second and third corners at the hit)."""
        faces, weights = np.full(len(origins), -1, np.int32), np.zeros((len(origins), 2), np.float32)
        if not self.casting:
            return faces, weights
        finished(self.tree_steps())
        for start in range(0, len(origins), RAY_BATCH):
            stop = min(start + RAY_BATCH, len(origins))
            _write(self.face_rays.data, origins[start:stop], directions[start:stop], lengths[start:stop])
            attributes = self.face_rays.evaluated_get(self._evaluate()).data.attributes
            faces[start:stop], weights[start:stop] = _nearest_faces(attributes, self._target_count,
                                                                     origins[start:stop], self.surfaces.corners)
        return faces, weights

    def _evaluate(self):
        """The temporary scene's depsgraph, evaluated: it has none until the first request
        under ``temp_override``; then ``update()`` needs no context.  The cache looks away: the
        ray mesh's updates are no caster's change."""
        with CHANGES.own_updates():
            if self._depsgraph is None:
                with bpy.context.temp_override(scene=self.scene, view_layer=self.scene.view_layers[0]):
                    self._depsgraph = bpy.context.evaluated_depsgraph_get()
            else:
                self._depsgraph.update()
        return self._depsgraph

    def close(self):
        """Remove every datablock the engine made; it can be called again."""
        living = [datablock for datablock in reversed(self._made) if alive(datablock)]
        self._made.clear()
        self._depsgraph = None
        if living:
            bpy.data.batch_remove(living)

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.close()


def _triangle_mesh(positions, triangles):
    mesh = bpy.data.meshes.new(PREFIX + " Casters")
    mesh.vertices.add(len(positions))
    mesh.attributes['position'].data.foreach_set('vector', positions.reshape(-1))
    mesh.loops.add(triangles.size)
    mesh.attributes['.corner_vert'].data.foreach_set('value', triangles.reshape(-1))
    mesh.polygons.add(len(triangles))
    mesh.polygons.foreach_set('loop_start', np.arange(0, triangles.size, 3, dtype=np.int32))
    mesh.update(calc_edges=True)
    return mesh


def _write(mesh, origins, directions, lengths):
    """Rays as the points of ``mesh``: their origins, directions and lengths."""
    if len(mesh.vertices) != len(origins):
        mesh.clear_geometry()
        mesh.vertices.add(len(origins))   # points only: no edges, no faces
        mesh.attributes.new(DIRECTION, 'FLOAT_VECTOR', 'POINT')
        mesh.attributes.new(LENGTH, 'FLOAT', 'POINT')
    # Attribute writes copy memory; vertices' 'co' would take a slow path per element.
    mesh.attributes['position'].data.foreach_set('vector', origins.reshape(-1))
    mesh.attributes[DIRECTION].data.foreach_set('vector', directions.reshape(-1))
    mesh.attributes[LENGTH].data.foreach_set('value', lengths)
    mesh.update()   # Blender 4.2 sees the writes only once tagged


def _surface_mesh(positions, triangles, first_face):
    """A caster mesh whose corners say their face's number and barycentric weights (``FACE``)."""
    mesh = _triangle_mesh(positions, triangles)
    numbers = np.arange(first_face + 1, first_face + 1 + len(triangles), dtype=np.int64)
    values = np.zeros((len(triangles), 3, 4), np.float32)
    values[:, :, 0] = (numbers % FACE_DIGITS)[:, None]
    values[:, :, 1] = (numbers // FACE_DIGITS)[:, None]
    values[:, 1, 2] = values[:, 2, 3] = 1.0
    mesh.attributes.new(FACE, 'FLOAT_COLOR', 'CORNER').data.foreach_set('color', values.reshape(-1))
    return mesh


def _nearest_faces(attributes, targets, origins, corners):
    """(faces (n,) int32, -1 where none, weights (n, 2)) of the nearest hit over the targets'
    ``FOUND`` attributes (``_face_tree``) of rays from ``origins`` (n, 3), a hit's distance
    found from its triangle's ``corners`` (T, 3, 3) where several targets are hit."""
    count = len(origins)
    faces, weights = np.full(count, -1, np.int32), np.zeros((count, 2), np.float32)
    nearest = np.full(count, np.inf, np.float32)
    found = np.empty((count, 4), np.float32)
    for target in range(targets):
        attributes[f"{FOUND}{target}"].data.foreach_get('color', found.reshape(-1))
        number = np.rint(found[:, 0]).astype(np.int64) + FACE_DIGITS * np.rint(found[:, 1]).astype(np.int64)
        hit = np.flatnonzero(number > 0)
        if targets > 1:
            distance = _distances(origins[hit], corners[number[hit] - 1], found[hit, 2:])
            nearer = distance < nearest[hit]
            hit = hit[nearer]
            nearest[hit] = distance[nearer]
        faces[hit] = number[hit] - 1
        weights[hit] = found[hit, 2:]
    return faces, weights


def _distances(origins, corners, weights):
    """Distances (n,) from ``origins`` (n, 3) to the points of triangles ``corners`` (n, 3, 3)
    at the barycentric ``weights`` (n, 2) of their second and third corners."""
    points = corners[:, 0] + np.einsum('nc,nci->ni', weights, corners[:, 1:] - corners[:, :1])
    return np.sqrt(np.einsum('ni,ni->n', points - origins, points - origins))


def _geometry_tree(name):
    """A Geometry Nodes tree with a geometry input and output: (tree, group input, group output)."""
    tree = bpy.data.node_groups.new(name, 'GeometryNodeTree')
    tree.interface.new_socket("Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
    tree.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    return tree, tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput')


def _object_geometry(tree, obj):
    """An Object Info node's geometry output for ``obj``, in its own space."""
    info = tree.nodes.new('GeometryNodeObjectInfo')
    info.transform_space = 'ORIGINAL'
    info.inputs['Object'].default_value = obj
    return _socket(info.outputs, "Geometry")


def _join_tree(casters):
    """Nothing in -> the casters' meshes joined."""
    tree, _, group_out = _geometry_tree(PREFIX + " Join")
    join = tree.nodes.new('GeometryNodeJoinGeometry')
    for caster in reversed(casters):   # a multi-input socket puts the latest link first
        tree.links.new(_object_geometry(tree, caster), join.inputs["Geometry"])
    tree.links.new(join.outputs["Geometry"], _socket(group_out.inputs, "Geometry"))
    return tree


def _slab_bounds(mesh, count):
    """(axis (3,), ``count`` + 1 bounds along it) that part ``mesh``'s faces into ``count``
    slabs of about as many faces, from a sample of its vertices (read one by one: the mesh is
    big, and numpy's temporaries stay small)."""
    positions = mesh.attributes['position'].data
    rows = np.linspace(0, len(positions) - 1, min(SLAB_SAMPLES, len(positions))).astype(np.int64)
    sample = np.array([positions[int(row)].vector[:] for row in rows], np.float64)
    axis = np.eye(3)[np.argmax(np.ptp(sample, axis=0))]
    inner = np.quantile(sample @ axis, np.arange(1, count) / count)
    limit = float(np.finfo(np.float32).max)
    return axis, [-limit, *inner.tolist(), limit]


def _slab_tree(caster, axis, low, high):
    """Nothing in -> the faces of ``caster`` whose centres lie from ``low`` to below ``high``
    along ``axis``."""
    tree, _, group_out = _geometry_tree(PREFIX + " Slab")
    nodes, links = tree.nodes, tree.links
    along = nodes.new('ShaderNodeVectorMath')
    along.operation = 'DOT_PRODUCT'
    links.new(nodes.new('GeometryNodeInputPosition').outputs["Position"], along.inputs[0])
    along.inputs[1].default_value = axis.tolist()
    beyond = []
    for bound, operation in ((low, 'LESS_THAN'), (high, 'GREATER_EQUAL')):
        compare = nodes.new('FunctionNodeCompare')
        compare.data_type, compare.operation = 'FLOAT', operation
        links.new(_socket(along.outputs, "Value"), _socket(compare.inputs, "A"))
        _socket(compare.inputs, "B").default_value = bound
        beyond.append(compare.outputs["Result"])
    delete = nodes.new('GeometryNodeDeleteGeometry')
    delete.domain, delete.mode = 'FACE', 'ALL'
    links.new(_object_geometry(tree, caster), delete.inputs["Geometry"])
    links.new(_either(tree, *beyond), delete.inputs["Selection"])
    links.new(delete.outputs["Geometry"], _socket(group_out.inputs, "Geometry"))
    return tree


def _raycast_tree(targets):
    """Points -> Raycast(position, ray_direction, ray_length) against each of ``targets``,
    any hit -> ray_hit."""
    tree, group_in, group_out = _geometry_tree(PREFIX)
    nodes, links = tree.nodes, tree.links
    position = nodes.new('GeometryNodeInputPosition').outputs["Position"]
    inputs = {}
    for name, data_type in ((DIRECTION, 'FLOAT_VECTOR'), (LENGTH, 'FLOAT')):
        attribute = nodes.new('GeometryNodeInputNamedAttribute')
        attribute.data_type = data_type
        attribute.inputs["Name"].default_value = name
        inputs[name] = _socket(attribute.outputs, "Attribute")
    hit = None
    for target in targets:
        cast = nodes.new('GeometryNodeRaycast')
        links.new(_object_geometry(tree, target), _socket(cast.inputs, "Target Geometry"))
        links.new(position, _socket(cast.inputs, "Source Position"))
        links.new(inputs[DIRECTION], _socket(cast.inputs, "Ray Direction"))
        links.new(inputs[LENGTH], _socket(cast.inputs, "Ray Length"))
        hit = _socket(cast.outputs, "Is Hit") if hit is None else _either(tree, hit, _socket(cast.outputs, "Is Hit"))
    store = nodes.new('GeometryNodeStoreNamedAttribute')
    store.data_type, store.domain = 'BOOLEAN', 'POINT'
    store.inputs["Name"].default_value = HIT
    links.new(_socket(group_in.outputs, "Geometry"), store.inputs["Geometry"])
    if hit is not None:
        links.new(hit, _socket(store.inputs, "Value"))
    links.new(store.outputs["Geometry"], _socket(group_out.inputs, "Geometry"))
    return tree


def _face_tree(targets):
    """Points -> Raycast(position, ray_direction, ray_length) against each of ``targets``: its
    ``FACE`` at the hit -> ``FOUND{i}`` (0 where none).  One store a target: each store
    evaluates its Raycast node again."""
    tree, group_in, group_out = _geometry_tree(PREFIX + " Faces")
    nodes, links = tree.nodes, tree.links
    position = nodes.new('GeometryNodeInputPosition').outputs["Position"]
    inputs = {}
    for name, data_type in ((DIRECTION, 'FLOAT_VECTOR'), (LENGTH, 'FLOAT'), (FACE, 'FLOAT_COLOR')):
        attribute = nodes.new('GeometryNodeInputNamedAttribute')
        attribute.data_type = data_type
        attribute.inputs["Name"].default_value = name
        inputs[name] = _socket(attribute.outputs, "Attribute")
    geometry = _socket(group_in.outputs, "Geometry")
    for number, target in enumerate(targets):
        cast = nodes.new('GeometryNodeRaycast')
        cast.data_type = 'FLOAT_COLOR'
        links.new(_object_geometry(tree, target), _socket(cast.inputs, "Target Geometry"))
        links.new(inputs[FACE], _socket(cast.inputs, "Attribute"))
        links.new(position, _socket(cast.inputs, "Source Position"))
        links.new(inputs[DIRECTION], _socket(cast.inputs, "Ray Direction"))
        links.new(inputs[LENGTH], _socket(cast.inputs, "Ray Length"))
        store = nodes.new('GeometryNodeStoreNamedAttribute')
        store.data_type, store.domain = 'FLOAT_COLOR', 'POINT'
        store.inputs["Name"].default_value = f"{FOUND}{number}"
        links.new(geometry, store.inputs["Geometry"])
        links.new(_socket(cast.outputs, "Attribute"), _socket(store.inputs, "Value"))
        geometry = store.outputs["Geometry"]
    links.new(geometry, _socket(group_out.inputs, "Geometry"))
    return tree


def _either(tree, first, second):
    either = tree.nodes.new('FunctionNodeBooleanMath')
    either.operation = 'OR'
    tree.links.new(first, either.inputs[0])
    tree.links.new(second, either.inputs[1])
    return either.outputs[0]


def leftovers():
    """Datablocks an engine made that came back (an undo, a redo) with no engine to own them."""
    return [datablock for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.node_groups, bpy.data.scenes,
                                         bpy.data.cameras, bpy.data.worlds)
            for datablock in collection if datablock.get(TAG)]


def purge_leftovers():
    found = leftovers()
    if found:
        bpy.data.batch_remove(found)
