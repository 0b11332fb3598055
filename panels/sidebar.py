# SPDX-License-Identifier: GPL-3.0-or-later
"""The Lambert Bake tab of the 3D Viewport's sidebar (Bake with its sub-panels, Compare, View), and
Lambert Bake in Properties > Render."""

import os

import bpy
from bpy.app.translations import pgettext_iface as iface_
from bl_ui.utils import PresetPanel

from ..kernels.methods import get_method
from ..engine import LIVE, PRESET_SUBDIR, compared_attributes, listed_specs, method_label, report_text
from .options import draw_bake_options, draw_header_option


class _LambertBakePanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Lambert Bake"


class LAMBERT_BAKE_PT_presets(PresetPanel, bpy.types.Panel):
    """The presets button in the Bake panel's header: the shipped presets and the user's own."""
    bl_label = "Bake Presets"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"
    preset_add_operator = "lambert_bake.preset_add"


class VIEW3D_PT_lambert_bake_bake(_LambertBakePanel, bpy.types.Panel):
    """Bake: what is baked, and the buttons; the options in the sub-panels below."""
    bl_label = "Bake"

    def draw_header_preset(self, context):
        LAMBERT_BAKE_PT_presets.draw_panel_header(self.layout)

    def draw(self, context):
        layout = self.layout
        meshes = sum(1 for obj in context.selected_objects if obj.type == 'MESH')
        # Translated as a template, then filled: Blender would not find the filled text.
        layout.label(text=iface_("{count} mesh(es) selected").format(count=meshes), icon='MESH_DATA', translate=False)
        draw_bake(layout, context.scene.lambert_bake)


def draw_bake(layout, settings):
    """What is baked, and the Bake and Bake All buttons."""
    draw_bake_options(layout.column(), settings, 'BAKE')
    row = layout.row(align=True)
    row.operator("lambert_bake.bake", text="Bake", icon='LIGHT')
    row.operator("lambert_bake.bake_all", text="Bake All", icon='LIGHT')


class _BakeOptionsPanel(_LambertBakePanel):
    """A sub-panel of Bake drawing one section of the engine's option table."""
    bl_parent_id = "VIEW3D_PT_lambert_bake_bake"
    section = None

    def draw_header(self, context):
        draw_header_option(self.layout, context.scene.lambert_bake, self.section)

    def draw(self, context):
        draw_bake_options(self.layout, context.scene.lambert_bake, self.section)


class VIEW3D_PT_lambert_bake_lights(_BakeOptionsPanel, bpy.types.Panel):
    bl_label = "Lights and Shadows"
    section = 'LIGHTS'


class VIEW3D_PT_lambert_bake_world(_BakeOptionsPanel, bpy.types.Panel):
    bl_label = "World"
    section = 'WORLD'


class VIEW3D_PT_lambert_bake_indirect(_BakeOptionsPanel, bpy.types.Panel):
    bl_label = "Bounced Light"
    section = 'INDIRECT'


class VIEW3D_PT_lambert_bake_output(_BakeOptionsPanel, bpy.types.Panel):
    bl_label = "Output"
    section = 'OUTPUT'


class VIEW3D_PT_lambert_bake_method(_BakeOptionsPanel, bpy.types.Panel):
    bl_label = "Method"
    bl_options = {'DEFAULT_CLOSED'}   # the paper's methods: for those who compare them
    section = 'METHOD'


class RENDER_PT_lambert_bake(bpy.types.Panel):
    """Properties > Render: where Blender's own Bake panel is, the bake and where its options are."""
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "render"
    bl_label = "Lambert Bake"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        draw_bake(self.layout, context.scene.lambert_bake)
        self.layout.label(text="Options: 3D Viewport > Sidebar > Lambert Bake", icon='INFO')


class LAMBERT_BAKE_UL_methods(bpy.types.UIList):
    """The comparison's method list, one row per entry."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        row.prop(item, "method", text="", emboss=False)
        size = row.row(align=True)
        size.enabled = get_method(item.method).uses_table
        size.prop(item, "table_size", text="")


class VIEW3D_PT_lambert_bake_compare(_LambertBakePanel, bpy.types.Panel):
    bl_label = "Compare"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.lambert_bake
        row = layout.row()
        if settings.compare_methods_filled:
            row.template_list("LAMBERT_BAKE_UL_methods", "", settings, "compare_methods", settings,
                              "compare_method_index", rows=4)
        else:
            # Never edited: the paper's list is what Compare will use.
            column = row.column(align=True)
            column.label(text="The paper's methods:")
            for spec in listed_specs(settings):
                column.label(text=spec.label, icon='DOT')
        buttons = row.column(align=True)
        buttons.operator("lambert_bake.method_add", icon='ADD', text="")
        buttons.operator("lambert_bake.method_remove", icon='REMOVE', text="")
        buttons.operator("lambert_bake.method_move_up", icon='TRIA_UP', text="")
        buttons.operator("lambert_bake.method_move_down", icon='TRIA_DOWN', text="")
        if settings.compare_methods_filled and 0 <= settings.compare_method_index < len(settings.compare_methods):
            item = settings.compare_methods[settings.compare_method_index]
            entry = layout.column()
            entry.enabled = get_method(item.method).uses_table
            entry.prop(item, "rounding")
        layout.prop(settings, "compare_directory")
        layout.prop(settings, "keep_attributes")
        layout.operator("lambert_bake.compare", icon='IMAGE_DATA')
        draw_results(layout, settings)


def draw_results(layout, settings):
    if not settings.compare_results:
        return
    box = layout.box()
    grid = box.grid_flow(row_major=True, columns=5, even_columns=False, align=True)
    for heading in ("Method", "ms", "M vl/s", "Eq. 6 %", "Mean Error"):
        grid.label(text=heading)
    for result in settings.compare_results:
        for text in (result.label, f"{result.kernel_ms:.2f}", f"{result.mvl_per_s:.0f}",
                     f"{result.eq6_percent:.4f}", f"{result.mean_error:.2g}"):
            grid.label(text=text)
    folder = os.path.dirname(settings.last_compare_report)
    box.operator("wm.path_open", text="Open Output Folder", icon='FILE_FOLDER').filepath = folder


class VIEW3D_PT_lambert_bake_view(_LambertBakePanel, bpy.types.Panel):
    bl_label = "View"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.lambert_bake
        obj = context.active_object
        names = compared_attributes(obj.data, settings.compare_results) if obj and obj.type == 'MESH' else []
        # Each button greys out through its operator's poll, with the reason as its tooltip.
        if settings.side_by_side is None:
            layout.operator("lambert_bake.side_by_side", icon='SEQ_STRIP_DUPLICATE')
        else:
            layout.operator("lambert_bake.side_by_side_clear", icon='X')
        solo = layout.column(align=True)
        solo.label(text="Solo:" if names else "Solo: run Compare first")
        for name in names:
            shown = obj.data.color_attributes.active_color_name == name
            solo.operator("lambert_bake.solo", text=method_label(name, settings.compare_results),
                          depress=shown).attribute = name
        draw_live(layout)


def draw_live(layout):
    running = LIVE.running
    layout.operator("lambert_bake.live_toggle", icon='PAUSE' if running else 'PLAY', depress=running,
                    text="Stop Live Relighting" if running else "Live Relighting")
    if LIVE.message:
        layout.label(text=report_text(LIVE.message), translate=False, icon='PAUSE' if LIVE.paused else 'INFO')
    for label, rates in LIVE.rates.items():
        column = layout.column(align=True)
        column.label(text=f"{label}: {rates[-1]:.0f} Hz")
        column.label(text="  " + " ".join(f"{rate:.0f}" for rate in rates))
