# SPDX-License-Identifier: GPL-3.0-or-later
"""Solo: show one compared method's attribute on the active object."""

import bpy
from bpy.props import StringProperty

from .geometry_cache import CACHE
from .operator_support import ObjectModeOperator


class LAMBERT_BAKE_OT_solo(ObjectModeOperator, bpy.types.Operator):
    """Show this color attribute on the active object (its active and render color)"""
    bl_idname = "lambert_bake.solo"
    bl_label = "Solo"
    bl_options = {'REGISTER', 'UNDO'}
    action = "solo a method"

    attribute: StringProperty(name="Attribute", description="The color attribute to show")

    def execute(self, context):
        obj = context.active_object
        if obj is None or obj.type != 'MESH' or self.attribute not in obj.data.color_attributes:
            self.report({'ERROR'}, f"The active object has no color attribute '{self.attribute}'")
            return {'CANCELLED'}
        # Showing another attribute changes no geometry: the kept geometry stays.
        CACHE.expect_own_write(obj.data)
        colors = obj.data.color_attributes
        colors.active_color_name = self.attribute
        colors.default_color_name = self.attribute
        return {'FINISHED'}
