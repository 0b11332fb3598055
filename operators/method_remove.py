# SPDX-License-Identifier: GPL-3.0-or-later
"""Remove the active entry of the comparison's method list."""

import bpy

from .scene_settings import compare_specs


class LAMBERT_BAKE_OT_method_remove(bpy.types.Operator):
    """Remove the selected method from the list of methods to compare"""
    bl_idname = "lambert_bake.method_remove"
    bl_label = "Remove Method"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        settings = context.scene.lambert_bake
        compare_specs(settings)
        if not settings.compare_methods:
            self.report({'ERROR'}, "The method list is already empty")
            return {'CANCELLED'}
        index = min(settings.compare_method_index, len(settings.compare_methods) - 1)
        settings.compare_methods.remove(index)
        settings.compare_method_index = max(0, min(index, len(settings.compare_methods) - 1))
        return {'FINISHED'}
