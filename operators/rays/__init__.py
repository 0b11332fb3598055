# SPDX-License-Identifier: GPL-3.0-or-later
"""The ray engine, one for every feature that needs rays: shadows, the world's light and
ambient occlusion.

- ``casters``: the meshes a Cycles render shows, as triangles in the bake's frame.
- ``engine``: ``RayEngine``, rays cast by Blender's Geometry Nodes Raycast node, in a
  temporary scene that leaves nothing behind.
- ``visibility``: what rays give a bake: each light's fraction, the world's light, ambient
  occlusion.
"""

import bpy

from . import engine

_HANDLERS = (bpy.app.handlers.undo_post, bpy.app.handlers.redo_post, bpy.app.handlers.load_post)


def register():
    for handlers in _HANDLERS:
        if engine.purge_leftovers not in handlers:
            handlers.append(engine.purge_leftovers)


def unregister():
    for handlers in _HANDLERS:
        if engine.purge_leftovers in handlers:
            handlers.remove(engine.purge_leftovers)
    engine.purge_leftovers()
