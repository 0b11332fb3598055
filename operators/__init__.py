# SPDX-License-Identifier: GPL-3.0-or-later
"""Everything that reads or writes Blender data: one operator per file."""

import bpy

from . import (bake, compare, geometry_cache, live, live_toggle, method_add, method_move, method_remove,
               scene_settings, side_by_side, side_by_side_clear, solo)

classes = (
    bake.LAMBERT_BAKE_OT_bake,
    compare.LAMBERT_BAKE_OT_compare,
    method_add.LAMBERT_BAKE_OT_method_add,
    method_remove.LAMBERT_BAKE_OT_method_remove,
    method_move.LAMBERT_BAKE_OT_method_move,
    side_by_side.LAMBERT_BAKE_OT_side_by_side,
    side_by_side_clear.LAMBERT_BAKE_OT_side_by_side_clear,
    solo.LAMBERT_BAKE_OT_solo,
    live_toggle.LAMBERT_BAKE_OT_live_toggle,
)

_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    scene_settings.register()
    geometry_cache.register()
    live.register()
    _register_classes()


def unregister():
    _unregister_classes()
    live.unregister()
    geometry_cache.unregister()
    scene_settings.unregister()
