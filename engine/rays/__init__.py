# SPDX-License-Identifier: GPL-3.0-or-later
"""Rays, one engine for every feature that needs them: shadows, the world's light and
ambient occlusion.

- ``casters``: the meshes a Cycles render shows, as triangles in the bake's frame.
- ``raycast``: ``RayEngine``, rays cast by Blender's Geometry Nodes Raycast node, in a
  temporary scene that leaves nothing behind.
- ``visibility``: what rays give a bake: each light's fraction, the world's light, ambient
  occlusion; and what live relighting keeps of them.
"""

from ..scene.changes import CHANGES
from . import raycast


class _Leftovers:
    """Undo, redo or a file load can bring an engine's datablocks back: they are removed."""

    @staticmethod
    def undone():
        raycast.purge_leftovers()

    loaded = undone


LEFTOVERS = _Leftovers()


def register():
    CHANGES.subscribe(LEFTOVERS)


def unregister():
    CHANGES.unsubscribe(LEFTOVERS)
    raycast.purge_leftovers()
