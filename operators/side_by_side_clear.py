# SPDX-License-Identifier: GPL-3.0-or-later
"""Remove the side-by-side layout: everything it added, and the shading it changed."""

import json

import bpy

from .side_by_side import viewports


class LAMBERT_BAKE_OT_side_by_side_clear(bpy.types.Operator):
    """Remove the side-by-side copies, their meshes and labels, and restore the viewport shading"""
    bl_idname = "lambert_bake.side_by_side_clear"
    bl_label = "Remove Side by Side"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        settings = context.scene.lambert_bake
        collection = settings.side_by_side
        if collection is None:
            self.report({'ERROR'}, "No side-by-side layout to remove")
            return {'CANCELLED'}
        for obj in list(collection.objects):
            data = obj.data
            bpy.data.objects.remove(obj)
            if data is not None and data.users == 0:
                (bpy.data.meshes if isinstance(data, bpy.types.Mesh) else bpy.data.curves).remove(data)
        bpy.data.collections.remove(collection)
        settings.side_by_side = None
        state = json.loads(settings.layout_state or '{}')
        for name in state.get('fonts', ()):
            font = bpy.data.fonts.get(name)
            if font is not None and font.users == 0:
                bpy.data.fonts.remove(font)
        for space, (shading, color) in zip(viewports(context), state.get('shading', ())):
            space.shading.type = shading
            space.shading.color_type = color
        settings.layout_state = ""
        return {'FINISHED'}
