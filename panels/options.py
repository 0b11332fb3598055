# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake options, drawn in the order of the engine's table, greyed out where they do not apply."""

from ..engine import layout_rows


def draw_bake_options(layout, options):
    """The bake options of ``options`` (the scene's settings)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    for row in layout_rows(options):
        if row.note:
            layout.label(text=row.note, icon='INFO')
            continue
        column = layout.column()
        column.enabled = row.enabled
        column.prop(options, row.name)
