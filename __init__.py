# SPDX-License-Identifier: GPL-3.0-or-later
"""Lambert Bake: direct diffuse lighting baked into color attributes with numpy kernels.

Registration only: the scene's settings, the engine's handlers, the operators and their menu
entries, the panels and the ``lambert_bake`` command line.  Both functions can run any number of times.
"""

import bpy
from bpy.props import PointerProperty

from . import cli, engine, panels, translations
from .operators import bake, compare, method_list, presets, properties, view

classes = (properties.classes + bake.classes + compare.classes + method_list.classes + view.classes + presets.classes
           + panels.classes)

_cli_command = None


def register():
    global _cli_command
    for cls in classes:
        if not cls.is_registered:
            bpy.utils.register_class(cls)
    bpy.types.Scene.lambert_bake = PointerProperty(type=properties.LAMBERT_BAKE_PG_settings)
    engine.register()
    translations.register()
    presets.install_shipped_presets()
    bake.register_menus()
    if _cli_command is None:
        _cli_command = bpy.utils.register_cli_command("lambert_bake", cli.main)


def unregister():
    global _cli_command
    if _cli_command is not None:
        bpy.utils.unregister_cli_command(_cli_command)
        _cli_command = None
    bake.unregister_menus()
    translations.unregister()
    engine.unregister()
    if hasattr(bpy.types.Scene, 'lambert_bake'):
        del bpy.types.Scene.lambert_bake
    for cls in reversed(classes):
        if cls.is_registered:
            bpy.utils.unregister_class(cls)
