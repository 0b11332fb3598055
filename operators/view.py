# SPDX-License-Identifier: GPL-3.0-or-later
"""The View panel's operators: side by side and its removal, solo, and live relighting."""

import bpy
from bpy.props import StringProperty

from ..engine import BakeError, BakeSettings, LIVE, Message, report_text, side_by_side
from .poll import ObjectModeOperator, active_mesh, in_object_mode, refuse


def _has_compared_attributes(cls, context):
    obj = context.active_object
    if not side_by_side.compared_attributes(obj.data, context.scene.lambert_bake.compare_results):
        return refuse(cls, Message("'{name}' has no compared attributes: run Compare first", name=obj.name))
    return True


class LAMBERT_BAKE_OT_side_by_side(bpy.types.Operator):
    """Lay out, beside the active object, one copy per compared method with its attribute and a \
label, and show attribute colors in Solid shading"""
    bl_idname = "lambert_bake.side_by_side"
    bl_label = "Side by Side"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        if context.scene.lambert_bake.side_by_side is not None:
            return refuse(cls, "A side-by-side layout is already shown: remove it first")
        return (in_object_mode(cls, context, Message("lay out the methods")) and active_mesh(cls, context)
                and _has_compared_attributes(cls, context))

    def execute(self, context):
        obj = context.active_object
        count = side_by_side.lay_out(context, obj)
        self.report({'INFO'}, report_text(Message("Laid out {count} methods beside '{name}'", count=count,
                                                  name=obj.name)))
        return {'FINISHED'}


class LAMBERT_BAKE_OT_side_by_side_clear(bpy.types.Operator):
    """Remove the side-by-side copies, their meshes and labels, and restore the viewport shading"""
    bl_idname = "lambert_bake.side_by_side_clear"
    bl_label = "Remove Side by Side"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.scene.lambert_bake.side_by_side is not None or refuse(cls, "No side-by-side layout to remove")

    def execute(self, context):
        side_by_side.remove(context)
        return {'FINISHED'}


class LAMBERT_BAKE_OT_solo(bpy.types.Operator):
    """Show this color attribute on the active object (its active and render color)"""
    bl_idname = "lambert_bake.solo"
    bl_label = "Solo"
    bl_options = {'REGISTER', 'UNDO'}

    attribute: StringProperty(name="Attribute", description="The color attribute to show")

    @classmethod
    def poll(cls, context):
        return (in_object_mode(cls, context, Message("solo a method")) and active_mesh(cls, context)
                and _has_compared_attributes(cls, context))

    def execute(self, context):
        mesh = context.active_object.data
        if self.attribute not in mesh.color_attributes:
            self.report({'ERROR'}, report_text(Message("The active object has no color attribute '{name}'",
                                                       name=self.attribute)))
            return {'CANCELLED'}
        side_by_side.show(mesh, self.attribute)
        return {'FINISHED'}


class LAMBERT_BAKE_OT_live_toggle(ObjectModeOperator, bpy.types.Operator):
    """Start or stop live relighting: while it runs, the selected meshes are re-baked with the \
scene's bake settings whenever a light changes or one of them moves"""
    bl_idname = "lambert_bake.live_toggle"
    bl_label = "Live Relighting"
    bl_options = {'REGISTER', 'UNDO'}   # an undo step: undoing past it stops relighting
    action = Message("relight live")

    @classmethod
    def poll(cls, context):
        return LIVE.running or super().poll(context)   # stopping is always possible

    def execute(self, context):
        if LIVE.running:
            LIVE.stop()
            context.scene.lambert_bake.live = False
            self.report({'INFO'}, report_text("Live relighting stopped"))
            return {'FINISHED'}
        settings = BakeSettings.from_properties(context.scene.lambert_bake)
        objects = [obj for obj in context.selected_objects if obj.type == 'MESH']
        context.scene.lambert_bake.live = True   # before the bake, whose evaluation takes this update in
        try:
            result = LIVE.start(context, settings, objects)
        except BakeError as error:
            context.scene.lambert_bake.live = False
            self.report({'ERROR'}, report_text(error.message))
            return {'CANCELLED'}
        self.report({'INFO'}, report_text(Message("Live relighting of {count} object(s)", count=len(result.objects))))
        return {'FINISHED'}


classes = (LAMBERT_BAKE_OT_side_by_side, LAMBERT_BAKE_OT_side_by_side_clear, LAMBERT_BAKE_OT_solo,
           LAMBERT_BAKE_OT_live_toggle)
