# SPDX-License-Identifier: GPL-3.0-or-later
"""Everything that reads or writes Blender data: one operator per file."""

import bpy

from . import bake

classes = (
    bake.LAMBERT_BAKE_OT_bake,
)


register, unregister = bpy.utils.register_classes_factory(classes)
