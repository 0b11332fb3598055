# SPDX-License-Identifier: GPL-3.0-or-later
"""Presets through Blender's own machinery: the shipped ones apply their values, and one the
user adds from the current settings gives them back."""

import os

import bpy
import pytest

from lambert_bake.engine import PRESETS, SCENE_OPTIONS, preset_file_name, preset_file_text
from lambert_bake.operators.presets import install_shipped_presets, preset_folder

MENU = "LAMBERT_BAKE_PT_presets"


def apply(name):
    path = os.path.join(preset_folder(), preset_file_name(name))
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
    path = os.path.join(preset_folder(), preset_file_name("Test Round Trip"))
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


def test_a_shipped_preset_the_user_removed_or_changed_stays_as_the_user_left_it(addon):
    removed = os.path.join(preset_folder(), preset_file_name("Preview"))
    changed = os.path.join(preset_folder(), preset_file_name("Final"))
    text = open(changed, encoding='utf-8').read()
    try:
        os.remove(removed)
        with open(changed, 'a', encoding='utf-8') as file:
            file.write("settings.world_samples = 999\n")
        install_shipped_presets()   # as at the next start
        assert not os.path.exists(removed)
        assert open(changed, encoding='utf-8').read().endswith("settings.world_samples = 999\n")
    finally:
        with open(removed, 'w', encoding='utf-8') as file:
            file.write(preset_file_text(PRESETS["Preview"]))
        with open(changed, 'w', encoding='utf-8') as file:
            file.write(text)
