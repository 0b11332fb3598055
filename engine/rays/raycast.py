# SPDX-License-Identifier: GPL-3.0-or-later
"""The ray engine: rays cast against the casters by Blender's Geometry Nodes Raycast node, in
a temporary scene that leaves nothing behind.  See docs/design.md."""

import bpy
import numpy as np

from ...kernels.rays import RAY_BATCH
from ..scene.changes import CHANGES
from ..scene.rendered import TAG, alive, keep_temporary
from .casters import caster_meshes

PREFIX = ".LambertBake Rays"
DIRECTION, LENGTH, HIT = "ray_direction", "ray_length", "ray_hit"


def _socket(sockets, name):
    """The first enabled socket called ``name``: socket lists differ between Blender versions."""
    return next(socket for socket in sockets if socket.name == name and getattr(socket, 'enabled', True))


class RayEngine:
    """Rays against the casters of a render's view (``scene.rendered.SceneView``; those
    ``blockers``, a light's shadow linking, lets through; None: all), in ``frame``; a context
    manager that removes everything it made.  ``low`` and ``high``: the casters' bounding box
    in frame units.  Made while the view is read; cast any time after."""

    def __init__(self, view, frame, blockers=None, warnings=None):
        self.frame = frame
        self._made = []
        self._depsgraph = None
        try:
            self._build(view, frame, blockers, warnings)
        except BaseException:
            self.close()
            raise

    def _keep(self, datablock):
        return keep_temporary(self._made, datablock)

    def _build(self, view, frame, blockers, warnings):
        self.scene = self._keep(bpy.data.scenes.new(PREFIX))
        casters, lows, highs = [], [], []
        for mesh, low, high in caster_meshes(view, frame, _triangle_mesh, blockers, warnings):
            if mesh is not None:
                casters.append(self._keep(bpy.data.objects.new(PREFIX + " Casters", self._keep(mesh))))
                lows.append(low)
                highs.append(high)
        self.casting = any(len(caster.data.polygons) for caster in casters)
        self.has_cast = False
        self.low, self.high = (np.min(lows, axis=0), np.max(highs, axis=0)) if casters else (None, None)
        for caster in casters:
            self.scene.collection.objects.link(caster)
        target = casters[0] if len(casters) == 1 else self._joined(casters)
        self.rays = self._keep(bpy.data.meshes.new(PREFIX))
        ray_object = self._keep(bpy.data.objects.new(PREFIX, self.rays))
        ray_object.modifiers.new("Raycast", 'NODES').node_group = self._keep(_raycast_tree(target))
        self.scene.collection.objects.link(ray_object)
        self.ray_object = ray_object

    def _joined(self, casters):
        """An object whose evaluated mesh joins ``casters``: evaluated once, it keeps the
        Raycast node's tree between casts as a single caster mesh does."""
        joined = self._keep(bpy.data.objects.new(PREFIX + " Joined", self._keep(bpy.data.meshes.new(PREFIX + " Joined"))))
        joined.modifiers.new("Join", 'NODES').node_group = self._keep(_join_tree(casters))
        self.scene.collection.objects.link(joined)
        return joined

    def build_tree(self):
        """One ray, so that the Raycast node builds its tree of the casters (kept from then on),
        unless it has cast already."""
        if self.casting and not self.has_cast:
            self.cast(np.zeros((1, 3), np.float32), np.array([[0.0, 0.0, 1.0]], np.float32), np.zeros(1, np.float32))

    def cast(self, origins, directions, lengths):
        """Hits (n,) bool of rays from ``origins`` along ``directions`` (n, 3) float32 for
        ``lengths`` (n,): a triangle at distance 0 is a hit, so start the rays off the surface."""
        hits = np.zeros(len(origins), bool)
        if not self.casting:
            return hits
        self.has_cast = True
        for start in range(0, len(origins), RAY_BATCH):
            stop = min(start + RAY_BATCH, len(origins))
            self._write(origins[start:stop], directions[start:stop], lengths[start:stop])
            evaluated = self.ray_object.evaluated_get(self._evaluate()).data
            evaluated.attributes[HIT].data.foreach_get('value', hits[start:stop])
        return hits

    def _write(self, origins, directions, lengths):
        mesh = self.rays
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


def _raycast_tree(caster):
    """Points -> Raycast(position, ray_direction, ray_length) against ``caster`` -> ray_hit."""
    tree, group_in, group_out = _geometry_tree(PREFIX)
    nodes, links = tree.nodes, tree.links
    cast = nodes.new('GeometryNodeRaycast')
    links.new(_object_geometry(tree, caster), _socket(cast.inputs, "Target Geometry"))
    links.new(nodes.new('GeometryNodeInputPosition').outputs["Position"], _socket(cast.inputs, "Source Position"))
    for name, data_type, socket in ((DIRECTION, 'FLOAT_VECTOR', "Ray Direction"), (LENGTH, 'FLOAT', "Ray Length")):
        attribute = nodes.new('GeometryNodeInputNamedAttribute')
        attribute.data_type = data_type
        attribute.inputs["Name"].default_value = name
        links.new(_socket(attribute.outputs, "Attribute"), _socket(cast.inputs, socket))
    store = nodes.new('GeometryNodeStoreNamedAttribute')
    store.data_type, store.domain = 'BOOLEAN', 'POINT'
    store.inputs["Name"].default_value = HIT
    links.new(_socket(group_in.outputs, "Geometry"), store.inputs["Geometry"])
    links.new(_socket(cast.outputs, "Is Hit"), _socket(store.inputs, "Value"))
    links.new(store.outputs["Geometry"], _socket(group_out.inputs, "Geometry"))
    return tree


def leftovers():
    """Datablocks an engine made that came back (an undo, a redo) with no engine to own them."""
    return [datablock for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.node_groups, bpy.data.scenes,
                                         bpy.data.cameras, bpy.data.worlds)
            for datablock in collection if datablock.get(TAG)]


def purge_leftovers():
    found = leftovers()
    if found:
        bpy.data.batch_remove(found)
