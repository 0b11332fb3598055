# SPDX-License-Identifier: GPL-3.0-or-later
"""The presets Lambert Bake ships: named values of some bake options (the README's recipes).

Each sets only its own options, so presets combine: *Game-ready 8-bit* after *Final* keeps
Final's samples."""

import ast

from bl_operators.presets import AddPresetBase

from .options import SCENE_OPTIONS

PRESETS = {
    "Preview": {'shadow_samples': 4, 'world_samples': 16},
    "Final": {'shadow_samples': 64, 'world_samples': 256},
    "Game-ready 8-bit": {'color_type': 'BYTE_COLOR', 'normalize': True, 'blend_mode': 'REPLACE', 'channel': 'RGB'},
    "AO in Alpha": {'bake_type': 'AO', 'channel': 'A', 'blend_mode': 'REPLACE', 'color_type': 'BYTE_COLOR'},
    "Bounced Light": {'bake_type': 'LIGHTING', 'bounces': 2},
}
PRESET_SUBDIR = "lambert_bake"   # under Blender's scripts/presets, where its preset menus look


def preset_file_name(name):
    """The file a preset of this name is kept in, named as Blender's preset operator names it."""
    return AddPresetBase.as_filename(name) + ".py"


def preset_file_text(values):
    """A preset as Blender's preset files are: a script that sets the scene's settings."""
    known = {option.name for option in SCENE_OPTIONS}
    assert set(values) <= known, set(values) - known
    lines = ["import bpy", "settings = bpy.context.scene.lambert_bake", ""]
    return "\n".join(lines + [f"settings.{name} = {value!r}" for name, value in values.items()]) + "\n"


def preset_values(text):
    """The option values a preset file sets (its ``settings.NAME = VALUE`` lines), read without
    running it."""
    known = {option.name for option in SCENE_OPTIONS}
    values = {}
    for node in ast.parse(text).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Attribute):
            target = node.targets[0]
            if isinstance(target.value, ast.Name) and target.value.id == 'settings' and target.attr in known:
                values[target.attr] = ast.literal_eval(node.value)
    return values
