# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison's method list: add, remove, move up and down.

A list never edited is the paper's; the first edit fills it with those entries.
"""

import bpy

from ..engine import Message, fill_method_list, listed_specs
from .poll import refuse


class LAMBERT_BAKE_OT_method_add(bpy.types.Operator):
    """Add the bake's current method, table size and rounding to the list of methods to compare"""
    bl_idname = "lambert_bake.method_add"
    bl_label = "Add Method"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        settings = context.scene.lambert_bake
        fill_method_list(settings)
        item = settings.compare_methods.add()
        item.method, item.table_size, item.rounding = settings.method, settings.table_size, settings.rounding
        settings.compare_method_index = len(settings.compare_methods) - 1
        return {'FINISHED'}


class LAMBERT_BAKE_OT_method_remove(bpy.types.Operator):
    """Remove the selected method from the list of methods to compare"""
    bl_idname = "lambert_bake.method_remove"
    bl_label = "Remove Method"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return bool(listed_specs(context.scene.lambert_bake)) or refuse(cls, "The method list is already empty")

    def execute(self, context):
        settings = context.scene.lambert_bake
        fill_method_list(settings)
        index = min(settings.compare_method_index, len(settings.compare_methods) - 1)
        settings.compare_methods.remove(index)
        settings.compare_method_index = max(0, min(index, len(settings.compare_methods) - 1))
        return {'FINISHED'}


class _MethodMove:
    """Move the selected entry ``step`` places; poll refuses a move past either end."""
    bl_options = {'REGISTER', 'UNDO'}
    step = 0

    @classmethod
    def poll(cls, context):
        settings = context.scene.lambert_bake
        index, count = settings.compare_method_index, len(listed_specs(settings))
        if not (0 <= index < count and 0 <= index + cls.step < count):
            return refuse(cls, Message("The selected method is already at the top") if cls.step < 0
                          else Message("The selected method is already at the bottom"))
        return True

    def execute(self, context):
        settings = context.scene.lambert_bake
        fill_method_list(settings)
        index = settings.compare_method_index
        settings.compare_methods.move(index, index + self.step)
        settings.compare_method_index = index + self.step
        return {'FINISHED'}


class LAMBERT_BAKE_OT_method_move_up(_MethodMove, bpy.types.Operator):
    """Move the selected method up the list of methods to compare"""
    bl_idname = "lambert_bake.method_move_up"
    bl_label = "Move Method Up"
    step = -1


class LAMBERT_BAKE_OT_method_move_down(_MethodMove, bpy.types.Operator):
    """Move the selected method down the list of methods to compare"""
    bl_idname = "lambert_bake.method_move_down"
    bl_label = "Move Method Down"
    step = 1


classes = (LAMBERT_BAKE_OT_method_add, LAMBERT_BAKE_OT_method_remove, LAMBERT_BAKE_OT_method_move_up,
           LAMBERT_BAKE_OT_method_move_down)
