# SPDX-License-Identifier: GPL-3.0-or-later
"""Lambert Bake: direct diffuse lighting baked into color attributes with numpy kernels."""

import bpy

from . import cli, operators, panels

_cli_command = None


def register():
    global _cli_command
    operators.register()
    panels.register()
    _cli_command = bpy.utils.register_cli_command("lambert_bake", cli.main)


def unregister():
    global _cli_command
    bpy.utils.unregister_cli_command(_cli_command)
    _cli_command = None
    panels.unregister()
    operators.unregister()
