# SPDX-License-Identifier: GPL-3.0-or-later
"""Drawing only: panels read properties and call operators, and change nothing themselves."""

from . import sidebar

classes = (
    sidebar.LAMBERT_BAKE_PT_presets,
    sidebar.VIEW3D_PT_lambert_bake_bake,
    sidebar.VIEW3D_PT_lambert_bake_lights,
    sidebar.VIEW3D_PT_lambert_bake_world,
    sidebar.VIEW3D_PT_lambert_bake_indirect,
    sidebar.VIEW3D_PT_lambert_bake_output,
    sidebar.VIEW3D_PT_lambert_bake_method,
    sidebar.RENDER_PT_lambert_bake,
    sidebar.LAMBERT_BAKE_UL_methods,
    sidebar.VIEW3D_PT_lambert_bake_compare,
    sidebar.VIEW3D_PT_lambert_bake_view,
)
