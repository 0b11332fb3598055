# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake engine: scene to arrays, the kernels, arrays to attributes.

- ``settings``: ``BakeSettings``, the plain record every entry point hands to ``bake``.
- ``scene``: the lights and meshes a bake reads, in world space.
- ``geometry_cache``: meshes read once and kept between bakes.
- ``attributes``: the color attribute a bake writes, checked before anything is written.
- ``pipeline``: the bake itself: check everything, then read, shade and write.
- ``live``: live relighting: re-bakes when lights or the live objects change.
- ``progress``: progress of long work; ``errors``: ``BakeError``, bad input.

The operators and the command line use ``bake``, ``BakeSettings`` and ``BakeError``.
"""

from . import geometry_cache, live
from .. import rays
from .errors import BakeError
from .pipeline import bake, kind_with_article
from .settings import BakeSettings

__all__ = ['BakeError', 'BakeSettings', 'bake', 'kind_with_article', 'register', 'unregister']


def register():
    geometry_cache.register()
    rays.register()
    live.register()


def unregister():
    live.unregister()
    rays.unregister()
    geometry_cache.unregister()
