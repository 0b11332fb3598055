# SPDX-License-Identifier: GPL-3.0-or-later
"""The Live Relighting toggle."""

import bpy

from .errors import BakeError
from .live import LIVE
from .operator_support import ObjectModeOperator
from .options import BakeSettings
from .pipeline import bake


class LAMBERT_BAKE_OT_live_toggle(ObjectModeOperator, bpy.types.Operator):
    """Start or stop live relighting: while it runs, the selected meshes are re-baked with the \
scene's bake settings whenever a light changes or one of them moves"""
    bl_idname = "lambert_bake.live_toggle"
    bl_label = "Live Relighting"
    bl_options = {'REGISTER'}
    action = "relight live"

    def execute(self, context):
        if LIVE.running:
            LIVE.stop([context.scene])
            self.report({'INFO'}, "Live relighting stopped")
            return {'FINISHED'}
        settings = BakeSettings.from_properties(context.scene.lambert_bake)
        objects = [obj for obj in context.selected_objects if obj.type == 'MESH']
        try:
            # A first bake checks everything once and fills the geometry cache.
            result = bake(context, settings, objects)
        except BakeError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        LIVE.start(context.scene, objects)
        self.report({'INFO'}, f"Live relighting of {len(result.objects)} object(s)")
        return {'FINISHED'}
