# SPDX-License-Identifier: GPL-3.0-or-later
"""The Lambert Bake tab of the 3D Viewport's sidebar."""

import bpy


class VIEW3D_PT_lambert_bake(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Lambert Bake"
    bl_label = "Lambert Bake"

    def draw(self, context):
        layout = self.layout
        layout.operator("lambert_bake.bake", icon='LIGHT')
        layout.label(text="Options: Adjust Last Operation (F9)")
