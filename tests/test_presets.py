# SPDX-License-Identifier: GPL-3.0-or-later
"""Presets through Blender's own machinery: the shipped ones apply their values, and one the
user adds from the current settings gives them back."""

import os

import bpy
import pytest

from lambert_bake.engine import PRESETS, SCENE_OPTIONS
from lambert_bake.operators.presets import preset_folder

MENU = "LAMBERT_BAKE_PT_presets"


def apply(name):
    path = os.path.join(preset_folder(), bpy.path.clean_name(name) + ".py")
    assert os.path.isfile(path), path
    assert bpy.ops.script.execute_preset(filepath=path, menu_idname=MENU) == {'FINISHED'}


def values(settings):
    return {option.name: (tuple(getattr(settings, option.name)) if option.kind == 'COLOR'
                          else getattr(settings, option.name)) for option in SCENE_OPTIONS}


@pytest.mark.parametrize('name', list(PRESETS))
def test_a_shipped_preset_sets_its_values_and_only_them(scene, name):
    settings = scene.lambert_bake
    settings.attribute_name, settings.intensity = "Mine", 2.5
    before = values(settings)
    apply(name)
    after = values(settings)
    assert {key: after[key] for key in PRESETS[name]} == PRESETS[name]
    assert {key: value for key, value in after.items() if key not in PRESETS[name]} == {
        key: value for key, value in before.items() if key not in PRESETS[name]}


def test_a_preset_the_user_adds_gives_the_settings_back(scene):
    settings = scene.lambert_bake
    settings.color_type, settings.world_samples, settings.ambient = 'BYTE_COLOR', 333, (0.1, 0.2, 0.3)
    saved = values(settings)
    assert bpy.ops.lambert_bake.preset_add(name="Test Round Trip") == {'FINISHED'}
    path = os.path.join(preset_folder(), "Test_Round_Trip.py")
    try:
        for option in SCENE_OPTIONS:   # everything back to its default
            settings.property_unset(option.name)
        assert values(settings) != saved
        apply("Test Round Trip")
        restored = values(settings)
        assert restored.pop('ambient') == pytest.approx(saved.pop('ambient'))
        assert restored == saved
    finally:
        os.remove(path)
