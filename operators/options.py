# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake options as Blender properties, made from the engine's one table of them.

The bake operator and the scene's settings take ``BakeOptions`` (the operator also
``TargetOptions``); each entry of the comparison's method list takes ``MethodOptions``.
"""

from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, StringProperty

from ..engine import METHOD_OPTIONS, OPTIONS, SCENE_OPTIONS

_PROPERTIES = {'BOOL': BoolProperty, 'INT': IntProperty, 'FLOAT': FloatProperty, 'ENUM': EnumProperty,
               'STRING': StringProperty, 'COLOR': FloatVectorProperty}


def blender_property(option):
    """The option as a Blender property: its label, tooltip, default, limits and choices."""
    keywords = {'name': option.label, 'description': option.tooltip, 'default': option.default}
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


def take_unset_options(operator, scene_settings):
    """The scene's settings are the operator's defaults: copy them into every option the
    caller did not set."""
    for option in SCENE_OPTIONS:
        if not operator.properties.is_property_set(option.name):
            setattr(operator, option.name, getattr(scene_settings, option.name))
