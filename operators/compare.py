# SPDX-License-Identifier: GPL-3.0-or-later
"""The Compare operator: run the chosen methods side by side and write the paper's figures."""

import bpy
from bpy.props import BoolProperty, StringProperty

from ..engine import BakeSettings, Job, Message, compare_steps, listed_specs, record_results, report_text
from .modal import JobOperator
from .poll import ObjectModeOperator


class LAMBERT_BAKE_OT_compare(JobOperator, ObjectModeOperator, bpy.types.Operator):
    """Bake every method of the scene's comparison list on the selected meshes, measure speed \
and error, and write renders, difference masks, a chart and a report into a new folder"""
    bl_idname = "lambert_bake.compare"
    bl_label = "Compare Methods"
    bl_options = {'REGISTER', 'UNDO'}
    action = Message("compare")

    # Unset, both take the scene's Lambert Bake settings.
    directory: StringProperty(name="Output Folder", subtype='DIR_PATH',
                              description="Folder in which the comparison makes a new subfolder")
    keep_attributes: BoolProperty(name="Keep Attributes", default=True,
                                  description="Keep each method's color attribute afterwards")

    def start(self, context):
        scene_settings = context.scene.lambert_bake
        directory = self.directory if self.properties.is_property_set("directory") else \
            scene_settings.compare_directory
        keep = self.keep_attributes if self.properties.is_property_set("keep_attributes") else \
            scene_settings.keep_attributes
        return Job(compare_steps(context, BakeSettings.from_properties(scene_settings),
                                 listed_specs(scene_settings), directory, keep))

    def finish(self, context, result):
        folder, report = result
        record_results(context.scene.lambert_bake, folder, report)
        self.report({'INFO'}, report_text(Message("Compared {methods} methods on {elements:,} elements: wrote {folder}",
                                                  methods=len(report['methods']),
                                                  elements=report['scene']['vertices'], folder=folder)))
        return {'FINISHED'}


classes = (LAMBERT_BAKE_OT_compare,)
