# SPDX-License-Identifier: GPL-3.0-or-later
"""Add an entry to the comparison's method list."""

import bpy

from .scene_settings import compare_specs


class LAMBERT_BAKE_OT_method_add(bpy.types.Operator):
    """Add the bake's current method, table size and rounding to the list of methods to compare"""
    bl_idname = "lambert_bake.method_add"
    bl_label = "Add Method"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        settings = context.scene.lambert_bake
        compare_specs(settings)  # a list never edited starts as the paper's
        item = settings.compare_methods.add()
        item.method, item.table_size, item.rounding = settings.method, settings.table_size, settings.rounding
        settings.compare_method_index = len(settings.compare_methods) - 1
        return {'FINISHED'}
