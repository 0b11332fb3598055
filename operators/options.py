# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake options as Blender properties, declared once, and their drawing.

The bake operator and the scene's settings both take ``BakeOptions``; each entry of the
comparison's method list takes ``MethodOptions``.  Defaults come from the engine's
``BakeSettings``.  ``draw_bake_options`` draws them, in the operator's redo panel and in
the sidebar.
"""

from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, StringProperty

from ..kernels.methods import METHODS, ROUNDING, TABLE_SIZE, get_method
from .baking.settings import BAKE_TYPES, BLEND_MODES, CHANNELS, COLOR_TYPES, DOMAINS, TOPOLOGY_MODIFIERS, BakeSettings

METHOD_ITEMS = [(method.identifier, method.label, method.description) for method in METHODS.values()]
ROUNDING_ITEMS = [(mode, mode.title(), description) for mode, description in ROUNDING.choices.items()]


def _items(choices):
    return [(identifier, label, description) for identifier, (label, description) in choices.items()]


class MethodOptions:
    """Mixin: how the Lambert cosine is computed, with the table's size and rounding."""
    method: EnumProperty(name="Method", description="How the Lambert cosine is computed",
                         items=METHOD_ITEMS, default=BakeSettings.method)
    # Soft limits only: an out-of-range size must reach the kernel's check and be
    # reported, not be clamped silently.
    table_size: IntProperty(name=TABLE_SIZE.label, description=TABLE_SIZE.description,
                            default=BakeSettings.table_size, soft_min=TABLE_SIZE.minimum,
                            soft_max=TABLE_SIZE.maximum)
    rounding: EnumProperty(name=ROUNDING.label, description=ROUNDING.description,
                           items=ROUNDING_ITEMS, default=BakeSettings.rounding)


class BakeOptions(MethodOptions):
    """Mixin: every bake option; the bake operator's properties and the scene's settings."""
    bake_type: EnumProperty(name="Bake Type", description="What is baked",
                            items=_items(BAKE_TYPES), default=BakeSettings.bake_type)
    domain: EnumProperty(name="Domain", description="Where the colors are stored",
                         items=_items(DOMAINS), default=BakeSettings.domain)
    color_type: EnumProperty(name="Color Type", description="How the colors are stored",
                             items=_items(COLOR_TYPES), default=BakeSettings.color_type)
    attribute_name: StringProperty(name="Attribute", description="Color attribute to bake into; "
                                   "created when missing", default=BakeSettings.attribute_name)
    blend_mode: EnumProperty(name="Blend", description="How the bake combines with the values the attribute "
                             "already has (a new attribute takes the bake)",
                             items=_items(BLEND_MODES), default=BakeSettings.blend_mode)
    channel: EnumProperty(name="Channel", description="Which channels take the bake; the others keep their values",
                          items=_items(CHANNELS), default=BakeSettings.channel)
    normalize: BoolProperty(name="Normalize", default=BakeSettings.normalize,
                            description="Scale the bake so that its largest magnitude is 1 (one factor for every "
                                        "object, reported), so that 8-bit colors keep the whole range")
    topology_modifiers: EnumProperty(name="Topology Modifiers", description="What a mesh gets whose modifiers "
                                     "change its topology, so that colors cannot be stored as it is evaluated",
                                     items=_items(TOPOLOGY_MODIFIERS), default=BakeSettings.topology_modifiers)
    intensity: FloatProperty(name="Intensity", description="Scale applied to the lights' contribution",
                             default=BakeSettings.intensity, min=0.0, soft_max=10.0)
    ambient: FloatVectorProperty(name="Ambient", description="Constant linear color added everywhere",
                                 subtype='COLOR', size=3, default=BakeSettings.ambient, min=0.0, soft_max=1.0)
    threads: IntProperty(name="Threads", description="Threads that share the work; 0 uses every core",
                         default=BakeSettings.threads, min=0, soft_max=64)
    shadows: BoolProperty(name="Shadows", default=BakeSettings.shadows,
                          description="Cast shadows: every mesh a render shows stops light, as in Cycles "
                                      "(objects with Shadow ray visibility off do not)")
    shadow_samples: IntProperty(name="Shadow Samples", default=BakeSettings.shadow_samples, min=1,
                                max=BakeSettings.SHADOW_SAMPLES_MAX, soft_max=256,
                                description="Rays per element for each soft light (a radius, an angle or an "
                                            "area), four times as many in penumbrae, where they disagree: "
                                            "more give smoother penumbrae and cost about proportionally more")
    world: BoolProperty(name="World", default=BakeSettings.world,
                        description="Light with the scene's world, as Cycles does: a Background colour or an "
                                    "equirectangular Environment Texture, stopped by every mesh that casts "
                                    "shadows")
    world_samples: IntProperty(name="World Samples", default=BakeSettings.world_samples, min=1,
                               max=BakeSettings.SHADOW_SAMPLES_MAX, soft_max=1024,
                               description="Rays per element towards the world, and for ambient occlusion: "
                                           "cosine-weighted and stratified, the same every bake")
    ao_distance: FloatProperty(name="AO Distance", default=BakeSettings.ao_distance, min=0.0, soft_max=100.0,
                               subtype='DISTANCE', unit='LENGTH',
                               description="How far a mesh occludes in an Ambient Occlusion bake; 0 takes the "
                                           "world's AO distance, as Cycles' AO bake does")


class BakeTargetOptions:
    """Mixin: the bake operator's own option, not kept in the scene's settings."""
    replace: BoolProperty(name="Replace", default=BakeSettings.replace,
                          description="Replace an existing attribute of that name that is not a color "
                                      "attribute of this domain and type")


def bake_option_names():
    """The names of every option of BakeOptions, its own and inherited."""
    return [name for cls in reversed(BakeOptions.__mro__) for name in getattr(cls, '__annotations__', {})]


def take_unset_options(operator, scene_settings):
    """The scene's settings are the operator's defaults: copy them into every option the
    caller did not set."""
    for name in bake_option_names():
        if not operator.properties.is_property_set(name):
            setattr(operator, name, getattr(scene_settings, name))


def draw_bake_options(layout, options):
    """The bake options of ``options`` (the operator, or the scene's settings)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(options, "bake_type")
    lighting = options.bake_type == 'LIGHTING'
    method = layout.column()
    method.enabled = lighting   # ambient occlusion has no Lambert cosine to compute
    method.prop(options, "method")
    table = method.column()
    # Table size and rounding mean nothing to a method without a table.
    table.enabled = get_method(options.method).uses_table
    table.prop(options, "table_size")
    table.prop(options, "rounding")
    layout.prop(options, "domain")
    layout.prop(options, "color_type")
    if options.color_type == 'BYTE_COLOR':
        layout.label(text="Byte colors are sRGB and clamped to 0..1", icon='INFO')
    layout.prop(options, "attribute_name")
    layout.prop(options, "blend_mode")
    layout.prop(options, "channel")
    layout.prop(options, "normalize")
    layout.prop(options, "topology_modifiers")
    light = layout.column()
    light.enabled = lighting
    light.prop(options, "intensity")
    light.prop(options, "ambient")
    light.prop(options, "shadows")
    light.prop(options, "shadow_samples")   # soft spots' cones and spreads are sampled without shadows too
    light.prop(options, "world")
    layout.prop(options, "world_samples")
    distance = layout.column()
    distance.enabled = not lighting
    distance.prop(options, "ao_distance")
    layout.prop(options, "threads")
