# SPDX-License-Identifier: GPL-3.0-or-later
"""Drawing only: panels read properties and call operators, and change nothing themselves."""

import bpy

from . import sidebar

classes = (
    sidebar.VIEW3D_PT_lambert_bake,
)


register, unregister = bpy.utils.register_classes_factory(classes)
