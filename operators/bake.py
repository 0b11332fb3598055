# SPDX-License-Identifier: GPL-3.0-or-later
"""The Bake operator: Lambert lighting of the selected meshes into a color attribute."""

import bpy

from .baking import BakeError, BakeSettings, bake
from .baking.progress import window_progress
from .options import BakeOptions, BakeTargetOptions, draw_bake_options, take_unset_options
from .poll import ObjectModeOperator


class LAMBERT_BAKE_OT_bake(ObjectModeOperator, BakeOptions, BakeTargetOptions, bpy.types.Operator):
    """Bake direct diffuse (Lambert) lighting from the scene's lights into a color attribute \
of the selected meshes"""
    bl_idname = "lambert_bake.bake"
    bl_label = "Bake Lambert Lighting"
    bl_options = {'REGISTER', 'UNDO'}
    action = "bake"

    def execute(self, context):
        take_unset_options(self, context.scene.lambert_bake)
        settings = BakeSettings.from_properties(self)
        try:
            with window_progress(context) as progress:
                result = bake(context, settings, progress=progress)
        except BakeError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        for warning in result.warnings:
            self.report({'WARNING'}, warning)
        self.report({'INFO'}, result.summary(settings))
        return {'FINISHED'}

    def draw(self, context):
        draw_bake_options(self.layout, self)
        self.layout.prop(self, "replace")


classes = (LAMBERT_BAKE_OT_bake,)
