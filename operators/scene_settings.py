# SPDX-License-Identifier: GPL-3.0-or-later
"""The scene's Lambert Bake settings, saved with the .blend: ``scene.lambert_bake``."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from ..kernels.methods import ROUNDING, TABLE_SIZE, MethodSpec, paper_comparison
from .options import METHOD_ITEMS, ROUNDING_ITEMS, BakeOptions, BakeSettings

DEFAULT_COMPARE_DIRECTORY = "//lambert_bake_compare"


class LAMBERT_BAKE_PG_method(bpy.types.PropertyGroup):
    """One entry of the comparison's method list."""
    method: EnumProperty(name="Method", items=METHOD_ITEMS, default=BakeSettings.method,
                         description="How this entry computes the Lambert cosine")
    table_size: IntProperty(name=TABLE_SIZE.label, description=TABLE_SIZE.description,
                            default=TABLE_SIZE.default, soft_min=TABLE_SIZE.minimum, soft_max=TABLE_SIZE.maximum)
    rounding: EnumProperty(name="Rounding", items=ROUNDING_ITEMS, default=BakeSettings.rounding,
                           description=ROUNDING.description)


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
    # Tells a list the user emptied from one never filled with the paper's default.
    compare_methods_filled: BoolProperty(default=False, options={'HIDDEN'},
                                         description="Whether the method list was ever filled")
    compare_directory: StringProperty(name="Output Folder", subtype='DIR_PATH', default=DEFAULT_COMPARE_DIRECTORY,
                                      description="Where each comparison writes a new subfolder of "
                                                  "images and reports")
    keep_attributes: BoolProperty(name="Keep Attributes", default=True,
                                  description="Keep each compared method's color attribute after the "
                                              "comparison, to flip between them")
    last_compare_report: StringProperty(name="Last Report", subtype='FILE_PATH',
                                        description="report.json of the last comparison")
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
    live: BoolProperty(name="Live Relighting", default=False,
                       description="Re-bake the live objects whenever a light changes or one of them moves")


def compare_specs(settings):
    """The method list as MethodSpecs; a list never filled gets the paper's set first."""
    if not settings.compare_methods_filled:
        for spec in paper_comparison():
            item = settings.compare_methods.add()
            item.method, item.table_size, item.rounding = spec.method, spec.table_size, spec.rounding
        settings.compare_methods_filled = True
    # (No methods on the PropertyGroups: the bpy 4.2 module crashes at exit after
    # unregistering a PropertyGroup class that defines one.)
    return [MethodSpec(item.method, item.table_size, item.rounding) for item in settings.compare_methods]


classes = (LAMBERT_BAKE_PG_method, LAMBERT_BAKE_PG_result, LAMBERT_BAKE_PG_settings)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Scene.lambert_bake = PointerProperty(type=LAMBERT_BAKE_PG_settings)


def unregister():
    del bpy.types.Scene.lambert_bake
    _unregister_classes()
