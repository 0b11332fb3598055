# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry read once and kept between bakes, and never served stale.  See docs/design.md."""

from dataclasses import dataclass
import hashlib

import bpy
import numpy as np

from ...kernels.geometry import MeshPiece
from .changes import CHANGES, watching
from .objects import read_array, read_piece

# Per-face and per-edge attributes that, with the positions and topology, make a mesh's
# corner normals.
_CORNER_NORMAL_INPUTS = ('sharp_face', 'sharp_edge', 'custom_normal')
_FIELDS = {'BOOLEAN': ('value', 1, bool), 'INT16_2D': ('value', 2, np.int32),
           'FLOAT_VECTOR': ('vector', 3, np.float32)}


def topology_digest(mesh):
    """What the normals depend on besides the positions (a vertex bake's too: its light is its
    corners'), as a digest; None when a part of it cannot be read (custom normals in Blender 4.2)."""
    if mesh.has_custom_normals and 'custom_normal' not in mesh.attributes:
        return None
    digest = hashlib.sha1(repr((len(mesh.vertices), len(mesh.edges), len(mesh.polygons), len(mesh.loops)))
                          .encode())
    parts = [('.corner_vert', 'value', 1, np.int32), ('.corner_edge', 'value', 1, np.int32),
             ('.edge_verts', 'value', 2, np.int32)]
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
    matrix: object    # the mathutils matrix the piece's world transform came from
    mesh: int         # session_uid of the object's mesh
    trusted: bool = True


class GeometryCache:
    def __init__(self):
        self._entries = {}
        self.reads = 0
        self.checks = 0

    def piece(self, obj, evaluated_object, evaluated_mesh, domain):
        """The object's MeshPiece for ``domain``: the kept one while trusted or, checked, while
        Blender's mesh still has the same positions and topology; else read again.  The
        directions its rays start off along, once found (``pipeline.read_pieces``), are kept with it."""
        key = (obj.session_uid, domain)
        entry = self._entries.get(key)
        if entry is None or entry.mesh != obj.data.session_uid or not entry.trusted or not watching():
            entry = self._checked(key, entry, obj, evaluated_object, evaluated_mesh, domain)
        matrix = evaluated_object.matrix_world
        if matrix != entry.matrix:
            entry.piece.set_matrix(np.array(matrix))
            entry.matrix = matrix.copy()
        return entry.piece

    def _checked(self, key, entry, obj, evaluated_object, evaluated_mesh, domain):
        positions = read_array(evaluated_mesh.attributes['position'].data, 'vector', len(evaluated_mesh.vertices),
                               3, np.float32)
        digest = topology_digest(evaluated_mesh)
        self.checks += 1
        if (entry is None or digest is None or entry.digest != digest
                or not np.array_equal(entry.piece.positions, positions)):
            entry = _Entry(read_piece(evaluated_object, evaluated_mesh, domain, positions), digest,
                           evaluated_object.matrix_world.copy(), obj.data.session_uid)
            self._entries[key] = entry
            self.reads += 1
        entry.mesh, entry.trusted = obj.data.session_uid, digest is not None
        return entry

    # What ``changes.CHANGES`` tells it.
    @property
    def interested(self):
        return bool(self._entries)   # nothing kept, nothing to look at

    def updated(self, scene, updates):
        self.note_updates(updates)

    def undone(self):
        self.keep_only({obj.session_uid for obj in bpy.data.objects})
        self.distrust_all()

    def frame_changed(self):
        self.distrust_all()   # animated meshes change without an edit

    def loaded(self):
        self.clear()

    def note_updates(self, updates):
        """Stop trusting the kept geometry of every object or mesh an update touched."""
        touched = set()
        for update in updates:
            original = update.id.original
            if update.is_updated_geometry:
                touched.add(original.session_uid)
                if isinstance(original, bpy.types.Object) and original.type == 'MESH':
                    touched.add(original.data.session_uid)
        for (object_uid, _), entry in self._entries.items():
            if object_uid in touched or entry.mesh in touched:
                entry.trusted = False

    def distrust_all(self):
        for entry in self._entries.values():
            entry.trusted = False

    def keep_only(self, session_uids):
        """Forget the objects that no longer exist."""
        for key in [key for key in self._entries if key[0] not in session_uids]:
            del self._entries[key]

    def nbytes(self):
        """Memory the kept geometry holds."""
        return sum(array.nbytes for entry in self._entries.values()
                   for array in (entry.piece.positions, entry.piece.normals, entry.piece.element_vertices,
                                 entry.piece.faces, entry.piece.start_directions, entry.piece.spacing,
                                 entry.piece.groups and entry.piece.groups.shares)
                   if array is not None)

    def clear(self):
        self._entries.clear()

    def __len__(self):
        return len(self._entries)


CACHE = GeometryCache()


def register():
    CHANGES.subscribe(CACHE)


def unregister():
    CHANGES.unsubscribe(CACHE)
    CACHE.clear()
