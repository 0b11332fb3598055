# SPDX-License-Identifier: GPL-3.0-or-later
"""The Bake operator: Lambert lighting of the selected meshes into a color attribute."""

import bpy

from ..panels.bake_options import draw_bake_options
from .errors import BakeError
from .options import BakeOptions, BakeSettings, BakeTargetOptions
from .pipeline import bake


class LAMBERT_BAKE_OT_bake(BakeOptions, BakeTargetOptions, bpy.types.Operator):
    """Bake direct diffuse (Lambert) lighting from the scene's lights into a color attribute \
of the selected meshes"""
    bl_idname = "lambert_bake.bake"
    bl_label = "Bake Lambert Lighting"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        if context.mode != 'OBJECT':
            cls.poll_message_set("Switch to Object Mode to bake")
            return False
        return True

    def execute(self, context):
        settings = BakeSettings.from_properties(self)
        window_manager = context.window_manager
        window_manager.progress_begin(0, 100)
        try:
            result = bake(context, settings,
                          progress=lambda done, total: window_manager.progress_update(100 * done // total))
        except BakeError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            window_manager.progress_end()
        for warning in result.warnings:
            self.report({'WARNING'}, warning)
        self.report({'INFO'}, result.summary(settings))
        return {'FINISHED'}

    def draw(self, context):
        draw_bake_options(self.layout, self)
        self.layout.prop(self, "replace")
