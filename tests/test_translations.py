# SPDX-License-Identifier: GPL-3.0-or-later
"""The interface in Portuguese: every title, label and option the add-on draws has its
translation, and where Blender is built with translations, switching the language shows it."""

import bpy
import pytest

from lambert_bake import classes, translations
from lambert_bake.engine import OPTIONS
from lambert_bake.engine.options import BYTE_NOTE

PORTUGUESE = translations.TRANSLATIONS["pt_BR"]


def test_every_title_option_and_choice_has_a_portuguese_translation(addon):
    # The presets button's label is the last preset applied (Blender sets it): its own is "Bake Presets".
    panels = [cls.bl_label for cls in classes if issubclass(cls, bpy.types.Panel) and not hasattr(cls, 'preset_subdir')]
    panels.append("Bake Presets")
    operators = [cls.bl_label for cls in classes if issubclass(cls, bpy.types.Operator)]
    choices = [label for option in OPTIONS if option.choices for label, _ in option.choices.values()]
    labels = panels + [option.label for option in OPTIONS] + choices + [BYTE_NOTE, "Bake", "Bake All",
                                                                        "{count} mesh(es) selected"]
    missing = [label for label in labels if ("*", label) not in PORTUGUESE]
    missing += [label for label in operators if ("Operator", label) not in PORTUGUESE]
    assert not missing, missing


@pytest.mark.skipif(not bpy.app.build_options.international,
                    reason="this Blender is built without translations (the PyPI bpy module is): it has no languages")
def test_switching_to_portuguese_changes_a_label(addon):
    view = bpy.context.preferences.view
    language, translate = view.language, view.use_translate_interface
    try:
        view.language, view.use_translate_interface = 'pt_BR', True
        assert bpy.app.translations.pgettext_iface("Lights and Shadows") == "Luzes e sombras"
    finally:
        view.language, view.use_translate_interface = language, translate
