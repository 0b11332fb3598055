# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake options: their values as a plain record, and as Blender properties.

Both are declared here once; the properties take their defaults from the record.
"""

from dataclasses import dataclass

from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, StringProperty

from ..kernels.methods import METHODS, ROUNDING, TABLE_SIZE


METHOD_ITEMS = [(method.identifier, method.label, method.description) for method in METHODS.values()]
ROUNDING_ITEMS = [(mode, mode.title(), description) for mode, description in ROUNDING.choices.items()]
DOMAIN_ITEMS = [
    ('POINT', "Vertex", "One color per vertex, from the smooth vertex normals"),
    ('CORNER', "Face Corner", "One color per face corner, from the corner normals: sharp edges "
                              "and custom normals show"),
]
COLOR_TYPE_ITEMS = [
    ('FLOAT_COLOR', "Float", "Linear 32-bit float color, unclamped: values above 1 are kept"),
    ('BYTE_COLOR', "Byte", "8-bit sRGB color: values are clamped to 0..1 and stored gamma encoded"),
]


@dataclass(frozen=True)
class BakeSettings:
    method: str = 'REFERENCE'
    table_size: int = TABLE_SIZE.default
    rounding: str = ROUNDING.default
    domain: str = 'POINT'
    color_type: str = 'FLOAT_COLOR'
    attribute_name: str = "LambertBake"
    intensity: float = 1.0
    ambient: tuple = (0.0, 0.0, 0.0)
    threads: int = 0
    replace: bool = False

    @classmethod
    def from_properties(cls, owner):
        """Settings from any property owner built on BakeOptions."""
        values = {name: getattr(owner, name) for name in cls.__dataclass_fields__ if hasattr(owner, name)}
        values['ambient'] = tuple(values.get('ambient', cls.ambient))
        return cls(**values)


class BakeOptions:
    """Mixin with the options shared by the bake operator and, later, the scene settings."""
    method: EnumProperty(name="Method", description="How the Lambert cosine is computed",
                         items=METHOD_ITEMS, default=BakeSettings.method)
    # Soft limits only: an out-of-range size must reach the kernel's check and be
    # reported, not be clamped silently.
    table_size: IntProperty(name=TABLE_SIZE.label, description=TABLE_SIZE.description,
                            default=BakeSettings.table_size, soft_min=TABLE_SIZE.minimum,
                            soft_max=TABLE_SIZE.maximum)
    rounding: EnumProperty(name=ROUNDING.label, description=ROUNDING.description,
                           items=ROUNDING_ITEMS, default=BakeSettings.rounding)
    domain: EnumProperty(name="Domain", description="Where the colors are stored",
                         items=DOMAIN_ITEMS, default=BakeSettings.domain)
    color_type: EnumProperty(name="Color Type", description="How the colors are stored",
                             items=COLOR_TYPE_ITEMS, default=BakeSettings.color_type)
    attribute_name: StringProperty(name="Attribute", description="Color attribute to bake into; "
                                   "created when missing", default=BakeSettings.attribute_name)
    intensity: FloatProperty(name="Intensity", description="Scale applied to the lights' contribution",
                             default=BakeSettings.intensity, min=0.0, soft_max=10.0)
    ambient: FloatVectorProperty(name="Ambient", description="Constant linear color added everywhere",
                                 subtype='COLOR', size=3, default=BakeSettings.ambient, min=0.0, soft_max=1.0)
    threads: IntProperty(name="Threads", description="Threads that share the work; 0 uses every core",
                         default=BakeSettings.threads, min=0, soft_max=64)


def take_unset_options(operator, scene_settings):
    """The scene's settings are the operator's defaults: copy them into every option the
    caller did not set."""
    for name in BakeOptions.__annotations__:
        if not operator.properties.is_property_set(name):
            setattr(operator, name, getattr(scene_settings, name))


class BakeTargetOptions:
    replace: BoolProperty(name="Replace", default=BakeSettings.replace,
                          description="Replace an existing attribute of that name that is not a color "
                                      "attribute of this domain and type")
