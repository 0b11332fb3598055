# SPDX-License-Identifier: GPL-3.0-or-later
"""The operators' and the scene's Blender properties: the bake options made from the engine's
one table of them (``BakeOptions``, ``TargetOptions``, ``MethodOptions``), and the property
groups saved with the .blend (``scene.lambert_bake``: the options, the comparison's method
list, folder and last results, the side-by-side layout)."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

from ..engine import (ADDON_PACKAGE, METHOD_OPTIONS, OPTIONS, PREFERENCE_OPTIONS, REPORT_JSON, SCENE_OPTIONS,
                      apply_preferences)

_PROPERTIES = {'BOOL': BoolProperty, 'INT': IntProperty, 'FLOAT': FloatProperty, 'ENUM': EnumProperty,
               'STRING': StringProperty, 'COLOR': FloatVectorProperty}


def blender_property(option):
    """The option as a Blender property: its label, tooltip, default, limits and choices."""
    keywords = {'name': option.label, 'description': option.description, 'default': option.default}
    if option.kind == 'ENUM':
        keywords['items'] = [(identifier, label, tooltip) for identifier, (label, tooltip) in option.choices.items()]
    if option.kind == 'COLOR':
        keywords['size'] = len(option.default)
    for keyword, value in (('min', option.minimum), ('max', option.maximum), ('soft_min', option.soft_minimum),
                           ('soft_max', option.soft_maximum), ('subtype', option.subtype), ('unit', option.unit)):
        if value is not None:
            keywords[keyword] = value
    return _PROPERTIES[option.kind](**keywords)


def annotations(options):
    """The class annotations that declare ``options`` as properties."""
    return {option.name: blender_property(option) for option in options}


class MethodOptions:
    """Mixin: how the Lambert cosine is computed, with the table's size and rounding."""
    __annotations__ = annotations(METHOD_OPTIONS)


class BakeOptions:
    """Mixin: every option the scene's settings keep; the bake operator's properties too."""
    __annotations__ = annotations(SCENE_OPTIONS)


class TargetOptions:
    """Mixin: the bake operator's options that the scene's settings do not keep."""
    __annotations__ = annotations([option for option in OPTIONS if not option.scene])


class LAMBERT_BAKE_preferences(bpy.types.AddonPreferences):
    """Preferences > Add-ons > Lambert Bake: what a new scene starts with."""
    bl_idname = ADDON_PACKAGE
    __annotations__ = annotations(PREFERENCE_OPTIONS)

    def draw(self, context):
        self.layout.use_property_split = True
        for option in PREFERENCE_OPTIONS:
            self.layout.prop(self, option.name)


def take_unset_options(operator, context):
    """The scene's settings are the operator's defaults: copy them into every option the
    caller did not set (a scene's option never set takes the preferences' first)."""
    apply_preferences(context, [context.scene])
    scene_settings = context.scene.lambert_bake
    for option in SCENE_OPTIONS:
        if not operator.properties.is_property_set(option.name):
            setattr(operator, option.name, getattr(scene_settings, option.name))


DEFAULT_COMPARE_DIRECTORY = "//lambert_bake_compare"


class LAMBERT_BAKE_PG_method(MethodOptions, bpy.types.PropertyGroup):
    """One entry of the comparison's method list."""


class LAMBERT_BAKE_PG_result(bpy.types.PropertyGroup):
    """One method's figures from the last comparison, for the panel and the side-by-side labels."""
    label: StringProperty(name="Method", description="Method and table size")
    attribute: StringProperty(name="Attribute", description="Color attribute holding this method's bake")
    kernel_ms: FloatProperty(name="Kernel ms", description="Median kernel time, in milliseconds")
    mvl_per_s: FloatProperty(name="M vertex-lights/s", description="Million vertex-lights per second")
    eq6_percent: FloatProperty(name="Eq. 6 %", description="The paper's image error against REFERENCE")
    mean_error: FloatProperty(name="Mean Error", description="Mean absolute error at the vertices, linear")


class LAMBERT_BAKE_PG_settings(BakeOptions, bpy.types.PropertyGroup):
    compare_methods: CollectionProperty(type=LAMBERT_BAKE_PG_method, name="Methods to Compare",
                                        description="The methods Compare runs, in order")
    # Tells a list the user emptied from one never filled, which is the paper's.
    compare_methods_filled: BoolProperty(default=False, options={'HIDDEN'},
                                         description="Whether the method list was ever filled")
    compare_directory: StringProperty(name="Output Folder", subtype='DIR_PATH', default=DEFAULT_COMPARE_DIRECTORY,
                                      description="Where each comparison writes a new subfolder of "
                                                  "images and reports")
    keep_attributes: BoolProperty(name="Keep Attributes", default=True,
                                  description="Keep each compared method's color attribute after the "
                                              "comparison, to flip between them")
    last_compare_report: StringProperty(name="Last Report", subtype='FILE_PATH',
                                        description=f"{REPORT_JSON} of the last comparison")
    compare_results: CollectionProperty(type=LAMBERT_BAKE_PG_result, name="Last Results",
                                        description="Each method's figures from the last comparison")
    compare_method_index: IntProperty(name="Active Method", default=0, min=0,
                                      description="The entry of the method list being edited")
    # The side-by-side layout: its collection, and the viewport shading it replaced.
    side_by_side: PointerProperty(type=bpy.types.Collection, name="Side by Side",
                                  description="The collection holding the side-by-side copies and labels")
    layout_state: StringProperty(name="Layout State", options={'HIDDEN'},
                                 description="What removing the side-by-side layout restores: viewport "
                                             "shading, and the fonts its labels loaded")
    # Set by the Live Relighting toggle, an undo step: undoing past it stops relighting.
    live: BoolProperty(name="Live Relighting", default=False, options={'HIDDEN'},
                       description="Whether live relighting was started in this state of the file "
                                   "(undo past the toggle stops it)")


classes = (LAMBERT_BAKE_PG_method, LAMBERT_BAKE_PG_result, LAMBERT_BAKE_PG_settings, LAMBERT_BAKE_preferences)
