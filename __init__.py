# SPDX-License-Identifier: GPL-3.0-or-later
"""Lambert Bake: direct diffuse lighting baked into color attributes with numpy kernels."""

from . import operators, panels


def register():
    operators.register()
    panels.register()


def unregister():
    panels.unregister()
    operators.unregister()
