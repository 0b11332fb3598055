# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake presets with Blender's own machinery: the operator that adds or removes one, and the
shipped presets put where Blender's preset menus look."""

import os
import sys

import bpy
from bl_operators.presets import AddPresetBase
from bpy.props import BoolProperty

from ..engine import PRESET_SUBDIR, PRESETS, SCENE_OPTIONS, preset_file_name, preset_file_text

PRESET_PANEL = "LAMBERT_BAKE_PT_presets"


class LAMBERT_BAKE_OT_preset_add(AddPresetBase, bpy.types.Operator):
    """Add a bake preset from the current settings, or remove the active one"""
    bl_idname = "lambert_bake.preset_add"
    bl_label = "Add Bake Preset"
    preset_menu = PRESET_PANEL
    preset_subdir = PRESET_SUBDIR
    preset_defines = ["settings = bpy.context.scene.lambert_bake"]
    preset_values = [f"settings.{option.name}" for option in SCENE_OPTIONS]
    # AddPresetBase's own, given tooltips.
    remove_name: BoolProperty(default=False, options={'HIDDEN', 'SKIP_SAVE'},
                              description="Remove the preset of this name")
    remove_active: BoolProperty(default=False, options={'HIDDEN', 'SKIP_SAVE'},
                                description="Remove the active preset")


def preset_folder():
    return bpy.utils.user_resource('SCRIPTS', path=os.path.join("presets", PRESET_SUBDIR), create=True)


SHIPPED = ".shipped"   # in the preset folder: the shipped presets written there once


def install_shipped_presets():
    """Write each shipped preset into the user's preset folder once: one the user changed is
    left as it is, and one the user removed stays removed.  A folder that cannot be written
    costs the presets menu its shipped entries, not the add-on its registration."""
    try:
        folder = preset_folder()
        record = os.path.join(folder, SHIPPED)
        written = set(open(record, encoding='utf-8').read().splitlines()) if os.path.exists(record) else set()
        for name, values in PRESETS.items():
            path = os.path.join(folder, preset_file_name(name))
            if name not in written and not os.path.exists(path):
                with open(path, 'w', encoding='utf-8') as file:
                    file.write(preset_file_text(values))
        with open(record, 'w', encoding='utf-8') as file:
            file.write("\n".join(sorted(written | set(PRESETS))) + "\n")
    except OSError as error:
        print(f"Lambert Bake: the shipped presets could not be written: {error}", file=sys.stderr)


classes = (LAMBERT_BAKE_OT_preset_add,)
