# SPDX-License-Identifier: GPL-3.0-or-later
"""The scene as a render sees it, read once and kept while it holds.

- ``rendered``: the render's view of the scene (``read_as_rendered``) and the engine's
  temporary datablocks.
- ``objects``: the meshes and lights a bake reads.
- ``world``: the world's light, read or rendered by Cycles.
- ``attributes``: the color attributes a bake checks, reads and writes.
- ``geometry_cache``: meshes read once and kept between bakes.
- ``changes``: the one owner of depsgraph, undo, frame and file-load invalidation.
"""

from . import changes, geometry_cache


def register():
    changes.register()
    geometry_cache.register()


def unregister():
    geometry_cache.unregister()
    changes.unregister()
