# SPDX-License-Identifier: GPL-3.0-or-later
"""Move the active entry of the comparison's method list up or down."""

import bpy
from bpy.props import EnumProperty

from .scene_settings import compare_specs


class LAMBERT_BAKE_OT_method_move(bpy.types.Operator):
    """Move the selected method up or down the list of methods to compare"""
    bl_idname = "lambert_bake.method_move"
    bl_label = "Move Method"
    bl_options = {'REGISTER', 'UNDO'}

    direction: EnumProperty(name="Direction", items=[('UP', "Up", "Towards the top of the list"),
                                                     ('DOWN', "Down", "Towards the bottom of the list")],
                            description="Where the method moves")

    def execute(self, context):
        settings = context.scene.lambert_bake
        compare_specs(settings)
        index = settings.compare_method_index
        target = index - 1 if self.direction == 'UP' else index + 1
        if not 0 <= index < len(settings.compare_methods) or not 0 <= target < len(settings.compare_methods):
            return {'CANCELLED'}
        settings.compare_methods.move(index, target)
        settings.compare_method_index = target
        return {'FINISHED'}
