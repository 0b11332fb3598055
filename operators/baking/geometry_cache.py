# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry read once and kept between bakes, dropped when Blender says it changed.

Reading normals is the dear part of a bake (Blender computes them on demand, and a
color attribute written by the previous bake has dropped them), so the meshes a bake
reads stay here, as Blender gave them.  A depsgraph handler forgets an object's
geometry when its mesh, modifiers or shape keys change; an object that only moves
keeps it and gets a new matrix.  The bake's own attribute writes also reach the
handler as geometry updates: each write is announced beforehand and its update is
then ignored.  Undo, redo and loading a file empty the cache.
"""

from dataclasses import dataclass

import bpy
from bpy.app.handlers import persistent
import numpy as np

from ...kernels.geometry import MeshPiece
from .scene import read_piece


@dataclass
class _Entry:
    piece: MeshPiece
    mesh: int        # session_uid of the object's mesh when it was read
    topology: tuple
    matrix: object   # the mathutils matrix the piece's world transform came from


class GeometryCache:
    def __init__(self):
        self._entries = {}
        self._own_writes = {}
        self.reads = 0

    def piece(self, obj, evaluated_object, evaluated_mesh, domain, shape):
        """The object's MeshPiece for ``domain``, read from Blender only when not kept;
        ``shape`` is the evaluated mesh's topology."""
        key = (obj.session_uid, domain)
        entry = self._entries.get(key)
        matrix = evaluated_object.matrix_world
        if entry is None or entry.mesh != obj.data.session_uid or entry.topology != shape:
            entry = _Entry(read_piece(evaluated_object, evaluated_mesh, domain), obj.data.session_uid, shape,
                           matrix.copy())
            self._entries[key] = entry
            self.reads += 1
        elif matrix != entry.matrix:
            entry.piece.set_matrix(np.array(matrix))
            entry.matrix = matrix.copy()
        return entry.piece

    def expect_own_write(self, mesh):
        """Announce a write of this mesh's attributes, whose depsgraph update is not a change."""
        self._own_writes[mesh.session_uid] = self._own_writes.get(mesh.session_uid, 0) + 1

    def note_updates(self, updates):
        """Forget the geometry of every object whose mesh, modifiers or shape keys changed."""
        changed_meshes, changed_objects = set(), set()
        for update in updates:
            if not update.is_updated_geometry:
                continue
            original = update.id.original
            if isinstance(original, bpy.types.Object):
                changed_objects.add(original.session_uid)
                if original.type == 'MESH':
                    changed_meshes.add(original.data.session_uid)
            elif isinstance(original, bpy.types.Mesh):
                changed_meshes.add(original.session_uid)
        own = {mesh for mesh in changed_meshes if self._own_writes.get(mesh, 0) > 0}
        for mesh in own:
            self._own_writes[mesh] -= 1
        stale = changed_meshes - own
        for key, entry in list(self._entries.items()):
            if entry.mesh in stale or (key[0] in changed_objects and entry.mesh not in own):
                del self._entries[key]

    def nbytes(self):
        """Memory the kept geometry holds."""
        return sum(array.nbytes for entry in self._entries.values()
                   for array in (entry.piece.positions, entry.piece.normals, entry.piece.element_vertices)
                   if array is not None)

    def clear(self):
        self._entries.clear()
        self._own_writes.clear()

    def __len__(self):
        return len(self._entries)


CACHE = GeometryCache()


@persistent
def _on_depsgraph_update(scene, depsgraph):
    if len(CACHE):  # nothing kept, nothing to forget: an unused add-on costs a scene nothing
        CACHE.note_updates(depsgraph.updates)


@persistent
def _on_data_replaced(*_):
    CACHE.clear()


_HANDLERS = ((bpy.app.handlers.depsgraph_update_post, _on_depsgraph_update),
             (bpy.app.handlers.undo_post, _on_data_replaced),
             (bpy.app.handlers.redo_post, _on_data_replaced),
             (bpy.app.handlers.load_post, _on_data_replaced))


def register():
    for handlers, handler in _HANDLERS:
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    for handlers, handler in _HANDLERS:
        if handler in handlers:
            handlers.remove(handler)
    CACHE.clear()
