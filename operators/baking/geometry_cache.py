# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry read once and kept between bakes, checked against Blender on every use.

Reading normals is the dear part of a bake: Blender computes them on demand, and a color
attribute written by the previous bake has dropped them.  So the meshes a bake reads stay
here as Blender gave them, and every later bake first reads what the normals are made of,
which is cheap (a copy of arrays Blender already holds), and compares:

- the positions, element for element, with the kept ones;
- the topology: the counts, and a SHA-1 digest of the face corners' vertices and edges and
  of the edges' vertices (together they fix every face and its winding);
- for face-corner normals also the sharp faces, sharp edges and custom normals.

Equal, the kept normals are what a fresh read would give; different, the mesh is read
again.  Nothing depends on which depsgraph updates arrived or on counting them, so no
sequence of bakes, edits, undo steps or file loads can serve stale geometry.  (Blender 4.2
keeps custom normals where Python cannot read them: such a mesh's corner normals are read
afresh every time.)  An object that only moved keeps its arrays and gets a new matrix.
Loading a file empties the cache, and an undo step drops the objects that are gone.
"""

from dataclasses import dataclass
import hashlib

import bpy
from bpy.app.handlers import persistent
import numpy as np

from ...kernels.geometry import MeshPiece
from .scene import read_array, read_piece

# Per-face and per-edge attributes that, with the positions and topology, make a mesh's
# corner normals.
_CORNER_NORMAL_INPUTS = ('sharp_face', 'sharp_edge', 'custom_normal')
_FIELDS = {'BOOLEAN': ('value', 1, bool), 'INT16_2D': ('value', 2, np.int32),
           'FLOAT_VECTOR': ('vector', 3, np.float32)}


def topology_digest(mesh, domain):
    """What the normals depend on besides the positions, as a digest; None when a part of it
    cannot be read (custom normals in Blender 4.2)."""
    if domain == 'CORNER' and mesh.has_custom_normals and 'custom_normal' not in mesh.attributes:
        return None
    digest = hashlib.sha1(repr((len(mesh.vertices), len(mesh.edges), len(mesh.polygons), len(mesh.loops)))
                          .encode())
    parts = [('.corner_vert', 'value', 1, np.int32), ('.corner_edge', 'value', 1, np.int32),
             ('.edge_verts', 'value', 2, np.int32)]
    if domain == 'CORNER':
        parts += [(name, *_FIELDS[mesh.attributes[name].data_type]) for name in _CORNER_NORMAL_INPUTS
                  if name in mesh.attributes]
    for name, field, width, dtype in parts:
        attribute = mesh.attributes.get(name)
        digest.update(name.encode())
        if attribute is not None:
            digest.update(read_array(attribute.data, field, len(attribute.data), width, dtype))
    return digest.digest()


@dataclass
class _Entry:
    piece: MeshPiece
    digest: bytes
    matrix: object   # the mathutils matrix the piece's world transform came from


class GeometryCache:
    def __init__(self):
        self._entries = {}
        self.reads = 0

    def piece(self, obj, evaluated_object, evaluated_mesh, domain):
        """The object's MeshPiece for ``domain``: the kept one when Blender's mesh still has
        the same positions and topology, else read again."""
        key = (obj.session_uid, domain)
        entry = self._entries.get(key)
        positions = read_array(evaluated_mesh.attributes['position'].data, 'vector', len(evaluated_mesh.vertices),
                               3, np.float32)
        digest = topology_digest(evaluated_mesh, domain)
        matrix = evaluated_object.matrix_world
        if (entry is None or digest is None or entry.digest != digest
                or not np.array_equal(entry.piece.positions, positions)):
            entry = _Entry(read_piece(evaluated_object, evaluated_mesh, domain, positions), digest, matrix.copy())
            self._entries[key] = entry
            self.reads += 1
        elif matrix != entry.matrix:
            entry.piece.set_matrix(np.array(matrix))
            entry.matrix = matrix.copy()
        return entry.piece

    def keep_only(self, session_uids):
        """Forget the objects that no longer exist."""
        for key in [key for key in self._entries if key[0] not in session_uids]:
            del self._entries[key]

    def nbytes(self):
        """Memory the kept geometry holds."""
        return sum(array.nbytes for entry in self._entries.values()
                   for array in (entry.piece.positions, entry.piece.normals, entry.piece.element_vertices)
                   if array is not None)

    def clear(self):
        self._entries.clear()

    def __len__(self):
        return len(self._entries)


CACHE = GeometryCache()


@persistent
def _on_undo(*_):
    CACHE.keep_only({obj.session_uid for obj in bpy.data.objects})


@persistent
def _on_load(*_):
    CACHE.clear()


_HANDLERS = ((bpy.app.handlers.undo_post, _on_undo),
             (bpy.app.handlers.redo_post, _on_undo),
             (bpy.app.handlers.load_post, _on_load))


def register():
    for handlers, handler in _HANDLERS:
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    for handlers, handler in _HANDLERS:
        if handler in handlers:
            handlers.remove(handler)
    CACHE.clear()
