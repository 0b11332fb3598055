# SPDX-License-Identifier: GPL-3.0-or-later
"""Everything that reads or writes Blender data: one operator per file."""

import bpy

from . import bake, compare, geometry_cache, scene_settings

classes = (
    bake.LAMBERT_BAKE_OT_bake,
    compare.LAMBERT_BAKE_OT_compare,
)

_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    scene_settings.register()
    geometry_cache.register()
    _register_classes()


def unregister():
    _unregister_classes()
    geometry_cache.unregister()
    scene_settings.unregister()
