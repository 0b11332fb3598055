# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake options, drawn in the order of the engine's table, greyed out where they do not apply."""

from ..engine import layout_rows


def draw_bake_options(layout, options, section=None):
    """The bake options of ``options`` (the scene's settings) that ``section``'s panel body
    draws (all of them without one), split into label and value as Blender's own panels."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    for row in layout_rows(options, section=section):
        if row.note:
            layout.label(text=row.note, icon='INFO')
        elif not (row.header and section):
            column = layout.column()
            column.enabled = row.enabled
            column.prop(options, row.name)


def draw_header_option(layout, options, section):
    """The toggle in ``section``'s panel header, if it has one."""
    for row in layout_rows(options, section=section):
        if row.header:
            layout.enabled = row.enabled
            layout.prop(options, row.name, text="")
