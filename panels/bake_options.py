# SPDX-License-Identifier: GPL-3.0-or-later
"""Drawing of the bake options, shared by the operator's redo panel and the sidebar."""

from ..kernels.methods import get_method


def draw_bake_options(layout, options):
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(options, "method")
    table = layout.column()
    # Table size and rounding mean nothing to a method without a table.
    table.enabled = get_method(options.method).uses_table
    table.prop(options, "table_size")
    table.prop(options, "rounding")
    layout.prop(options, "domain")
    layout.prop(options, "color_type")
    if options.color_type == 'BYTE_COLOR':
        layout.label(text="Byte colors are sRGB and clamped to 0..1", icon='INFO')
    layout.prop(options, "attribute_name")
    layout.prop(options, "intensity")
    layout.prop(options, "ambient")
    layout.prop(options, "threads")
