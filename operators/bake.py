# SPDX-License-Identifier: GPL-3.0-or-later
"""The Bake operators: Lambert lighting of the selected meshes, or of every mesh of the view
layer, into a color attribute; and their entries in the Object and Vertex Paint menus."""

import bpy

from ..engine import BakeSettings, Job, bake_steps, report_text, view_layer_meshes
from .modal import JobOperator
from .properties import BakeOptions, TargetOptions, take_unset_options
from .poll import BakeModeOperator


class _Bake(JobOperator, BakeModeOperator, BakeOptions, TargetOptions):
    # No draw(): the redo panel draws every option in the table's order.
    bl_options = {'REGISTER', 'UNDO'}

    def objects(self, context):
        """The objects to bake; None: the selected ones."""
        return None

    def start(self, context):
        take_unset_options(self, context)
        self._settings = BakeSettings.from_properties(self)
        return Job(bake_steps(context, self._settings, self.objects(context), short_steps=self.short_steps))

    def finish(self, context, result):
        for warning in result.warnings:
            self.report({'WARNING'}, report_text(warning))
        self.report({'INFO'}, report_text(result.summary(self._settings)))
        return {'FINISHED'}


class LAMBERT_BAKE_OT_bake(_Bake, bpy.types.Operator):
    """Bake direct diffuse (Lambert) lighting from the scene's lights into a color attribute \
of the selected meshes"""
    bl_idname = "lambert_bake.bake"
    bl_label = "Bake Lambert Lighting"


class LAMBERT_BAKE_OT_bake_all(_Bake, bpy.types.Operator):
    """Bake direct diffuse (Lambert) lighting into a color attribute of every mesh of the view \
layer, selected or not, hidden or not"""
    bl_idname = "lambert_bake.bake_all"
    bl_label = "Bake Lambert Lighting (All Meshes)"

    def objects(self, context):
        return view_layer_meshes(context.view_layer)


def draw_menu_entries(menu, _context):
    menu.layout.separator()
    menu.layout.operator(LAMBERT_BAKE_OT_bake.bl_idname, icon='LIGHT')
    menu.layout.operator(LAMBERT_BAKE_OT_bake_all.bl_idname, icon='LIGHT')


MENUS = ('VIEW3D_MT_object', 'VIEW3D_MT_paint_vertex')


def register_menus():
    for name in MENUS:
        menu = getattr(bpy.types, name)
        menu.remove(draw_menu_entries)   # registering again must not add a second entry
        menu.append(draw_menu_entries)


def unregister_menus():
    for name in MENUS:
        getattr(bpy.types, name).remove(draw_menu_entries)


classes = (LAMBERT_BAKE_OT_bake, LAMBERT_BAKE_OT_bake_all)
