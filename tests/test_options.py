# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake options are declared once: an entry of the engine's table reaches the settings,
the operator's and the scene's properties, the panel and the command line."""

import argparse

import bpy
from bpy.props import PointerProperty
import pytest

from lambert_bake import cli
from lambert_bake.engine import OPTIONS, SCENE_OPTIONS, BakeSettings, Option, layout_rows, settings_class
from lambert_bake.operators.properties import annotations

GLOW = Option('glow', "Glow", "A test option that no bake reads", 0.25, minimum=0.0, kind='FLOAT',
              soft_maximum=2.0, bake_types=('LIGHTING',))
TABLE = OPTIONS[:5] + (GLOW,) + OPTIONS[5:]


@pytest.fixture
def registered(addon):
    """A property group and an operator made from TABLE, registered for the test."""
    group = type('LAMBERT_BAKE_PG_test_options', (bpy.types.PropertyGroup,), {'__annotations__': annotations(TABLE)})
    operator = type('LAMBERT_BAKE_OT_test_options', (bpy.types.Operator,), {
        'bl_idname': 'lambert_bake.test_options', 'bl_label': "Test Options", '__annotations__': annotations(TABLE),
        'execute': lambda self, context: {'FINISHED'}})
    for cls in (group, operator):
        bpy.utils.register_class(cls)
    bpy.types.Scene.lambert_bake_test = PointerProperty(type=group)
    yield group, operator
    del bpy.types.Scene.lambert_bake_test
    for cls in (operator, group):
        bpy.utils.unregister_class(cls)


def test_an_option_added_to_the_table_reaches_the_settings(addon):
    settings = settings_class(TABLE)
    assert settings().glow == 0.25 and settings(glow=1.5).glow == 1.5
    assert settings().method == BakeSettings().method   # the others as before


def test_an_option_added_to_the_table_reaches_the_properties(registered):
    group, operator = registered
    for properties in (group.bl_rna.properties, bpy.ops.lambert_bake.test_options.get_rna_type().properties):
        glow = properties['glow']
        assert (glow.name, glow.description, glow.default, glow.hard_min, glow.soft_max) == (
            "Glow", "A test option that no bake reads", 0.25, 0.0, 2.0)
    scene_values = bpy.context.scene.lambert_bake_test
    scene_values.glow = 0.75
    assert settings_class(TABLE).from_properties(scene_values).glow == 0.75


def test_an_option_added_to_the_table_reaches_the_panel_in_its_place(registered):
    values = bpy.context.scene.lambert_bake_test
    rows = [row.name for row in layout_rows(values, TABLE) if row.name]
    assert rows == [option.name for option in TABLE] and rows.index('glow') == 5
    values.bake_type = 'AO'
    assert not next(row for row in layout_rows(values, TABLE) if row.name == 'glow').enabled   # lighting only


def test_an_option_added_to_the_table_reaches_the_command_line(addon):
    parser = argparse.ArgumentParser()
    cli.add_bake_options(parser, TABLE)
    assert parser.parse_args([]).glow == 0.25 and parser.parse_args(['--glow', '0.5']).glow == 0.5
    assert "A test option that no bake reads" in parser.format_help()


def test_the_table_is_every_declaration(addon):
    """Nothing declared beside the table: the settings, properties, panel and command line
    have exactly its options."""
    names = [option.name for option in OPTIONS]
    assert list(BakeSettings.__dataclass_fields__) == names
    assert set(names) <= set(bpy.ops.lambert_bake.bake.get_rna_type().properties.keys())
    scene_names = [option.name for option in SCENE_OPTIONS]
    assert set(scene_names) <= set(bpy.context.scene.lambert_bake.bl_rna.properties.keys())
    assert [row.name for row in layout_rows(bpy.context.scene.lambert_bake) if row.name] == scene_names
    parser = argparse.ArgumentParser()
    cli.add_bake_options(parser)
    assert set(vars(parser.parse_args([]))) == set(names)
    assert BakeSettings(**vars(parser.parse_args([]))) == BakeSettings()   # the same defaults everywhere
