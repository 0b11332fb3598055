# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake's options, declared once (``OPTIONS``), and ``BakeSettings``, the plain record of
their values that every entry point hands to the engine.  See docs/design.md."""

from dataclasses import dataclass, field, make_dataclass
import math
from typing import NamedTuple

from ..kernels.bounce import MAX_BOUNCES
from ..kernels.geometry import MAGNITUDE_LIMIT, MAX_MAGNITUDE
from ..kernels.methods import METHODS, ROUNDING, TABLE_SIZE, Parameter, get_method
from .errors import BakeError, Message

# identifier -> (label, description), for the properties and the command line's choices.
DOMAINS = {
    'POINT': ("Vertex", "One color per vertex, from the smooth vertex normals"),
    'CORNER': ("Face Corner", "One color per face corner, from the corner normals: sharp edges and custom "
                              "normals show"),
}
COLOR_TYPES = {
    'FLOAT_COLOR': ("Float", "Linear 32-bit float color, unclamped: values above 1 are kept"),
    'BYTE_COLOR': ("Byte", "8-bit sRGB color: values are clamped to 0..1 and stored gamma encoded"),
}

BLEND_MODES = {
    'REPLACE': ("Replace", "The bake replaces the attribute's values"),
    'MULTIPLY': ("Multiply", "The attribute's values times the bake: light on painted colours"),
    'ADD': ("Add", "The attribute's values plus the bake"),
}
CHANNELS = {
    'RGB': ("RGB", "Red, green and blue take the bake's colour; an existing attribute keeps its alpha"),
    'R': ("R", "Red takes the bake's luminance (linear, Rec. 709 weights); the other channels keep their values"),
    'G': ("G", "Green takes the bake's luminance (linear, Rec. 709 weights); the other channels keep their "
               "values"),
    'B': ("B", "Blue takes the bake's luminance (linear, Rec. 709 weights); the other channels keep their values"),
    'A': ("A", "Alpha takes the bake's luminance (linear, Rec. 709 weights); the other channels keep their "
               "values"),
}

TOPOLOGY_MODIFIERS = {
    'BEFORE': ("Bake Before Them", "A mesh whose modifiers change its topology (Subdivision, Mirror, Array) is "
                                   "baked as it is before its modifiers, with a warning; its evaluated mesh "
                                   "still casts shadows"),
    'REFUSE': ("Refuse", "A mesh whose modifiers change its topology is an error"),
}

BAKE_TYPES = {
    'LIGHTING': ("Lighting", "The lights' and the world's direct light, as Cycles' Diffuse bake with Direct "
                             "only"),
    'AO': ("Ambient Occlusion", "The share of each element's sky that no mesh hides within the AO distance, "
                                "as grey, as Cycles' Ambient Occlusion bake"),
}



@dataclass(frozen=True)
class Option(Parameter):
    """One bake option: a method's Parameter (name: the settings' field, the property, the
    command line's ``--name`` unless ``flag`` says otherwise; label, description (the
    tooltip), default, hard limits, ENUM choices identifier -> (label, tooltip)) with its kind
    (BOOL, INT, FLOAT, ENUM, STRING, COLOR), soft limits, the property's subtype and unit, and
    the bake types it applies to (drawn greyed out for the others).  ``scene``: kept in the
    scene's settings, the operator's defaults; ``method``: part of each entry of the
    comparison's method list too; ``table``: applies only to a method with a table; ``section``
    and ``header``: the panel that draws it, and whether as that panel's header toggle."""
    kind: str = 'BOOL'
    soft_minimum: float = None
    soft_maximum: float = None
    subtype: str = None
    unit: str = None
    bake_types: tuple = tuple(BAKE_TYPES)
    scene: bool = True
    method: bool = False
    table: bool = False
    flag: str = None
    section: str = 'OUTPUT'   # the panel that draws it: BAKE, LIGHTS, WORLD, INDIRECT, OUTPUT or METHOD
    header: bool = False      # drawn as its panel's header toggle
    preference: bool = False  # its default for new scenes is set in the add-on's preferences

    @property
    def command_line_flag(self):
        return self.flag or "--" + self.name.replace('_', '-')

    def applies(self, values):
        """Whether the option means something with ``values`` (an owner of the options)."""
        if values.bake_type not in self.bake_types:
            return False
        return not self.table or get_method(values.method).uses_table


def _option(name, kind, default, label, description, **details):
    return Option(name, label, description, default, kind=kind, **details)


SHADOW_SAMPLES_MAX = 4096
LIGHTING_ONLY = ('LIGHTING',)

OPTIONS = (   # in the order the panels draw them
    _option('bake_type', 'ENUM', 'LIGHTING', "Bake Type", "What is baked", choices=BAKE_TYPES, section='BAKE'),
    _option('shadows', 'BOOL', True, "Shadows", "Cast shadows: every mesh a render shows stops light, as in Cycles "
           "(objects with Shadow ray visibility off do not)", bake_types=LIGHTING_ONLY, section='LIGHTS', header=True),
    # Soft spots' cones and spreads are sampled without shadows too: not greyed out with them.
    _option('shadow_samples', 'INT', 16, "Shadow Samples", "Rays per element for each soft light (a radius, an angle "
           "or an area), four times as many in penumbrae, where they disagree: more give smoother penumbrae and "
           "cost about proportionally more", minimum=1, maximum=SHADOW_SAMPLES_MAX, soft_maximum=256,
           bake_types=LIGHTING_ONLY, section='LIGHTS'),
    _option('intensity', 'FLOAT', 1.0, "Intensity", "Scale applied to the lights' contribution", minimum=0.0,
           soft_maximum=10.0, bake_types=LIGHTING_ONLY, section='LIGHTS'),
    _option('ambient', 'COLOR', (0.0, 0.0, 0.0), "Ambient", "Constant linear color added everywhere", minimum=0.0,
           soft_maximum=1.0, subtype='COLOR', bake_types=LIGHTING_ONLY, section='LIGHTS'),
    _option('world', 'BOOL', True, "World", "Light with the scene's world, as Cycles does (any world shader Cycles "
           "renders), stopped by every mesh that casts shadows", bake_types=LIGHTING_ONLY, section='WORLD',
           header=True),
    _option('world_samples', 'INT', 64, "World Samples", "Rays per element towards the world (on average, with "
           "Adaptive Sampling), and for ambient occlusion: cosine-weighted and stratified, the same every bake",
           minimum=1, maximum=SHADOW_SAMPLES_MAX, soft_maximum=1024, section='WORLD'),
    _option('adaptive_sampling', 'BOOL', True, "Adaptive Sampling", "Spend the world's samples where its light is "
           "uncertain: a few rays at every element first, then each gets a quarter to four times the samples by "
           "how much its and its neighbours' rays disagree; off, every element gets the same rays. Not with "
           "Bounces under a uniform world with shadows: the world's rays are then the bounces', evenly spread",
           bake_types=LIGHTING_ONLY, section='WORLD'),
    _option('bounces', 'INT', 0, "Bounces", "Times light bounces off the meshes before it reaches an element, as "
           "Cycles' Diffuse bake with its Indirect pass: 0 bakes direct light only; each bounce takes the surfaces' "
           "colours (their materials' Base Color) and costs about one more World Samples' rays per element seen",
           minimum=0, maximum=MAX_BOUNCES, bake_types=LIGHTING_ONLY, section='INDIRECT'),
    _option('ao_distance', 'FLOAT', 0.0, "AO Distance", "How far a mesh occludes in an Ambient Occlusion bake; 0 "
           "takes the world's AO distance, as Cycles' AO bake does", minimum=0.0, soft_maximum=100.0,
           subtype='DISTANCE', unit='LENGTH', bake_types=('AO',), section='WORLD'),
    _option('attribute_name', 'STRING', "LambertBake", "Attribute", "Color attribute to bake into; created when "
           "missing", flag='--attribute', preference=True),
    _option('domain', 'ENUM', 'POINT', "Domain", "Where the colors are stored", choices=DOMAINS),
    _option('color_type', 'ENUM', 'FLOAT_COLOR', "Color Type", "How the colors are stored", choices=COLOR_TYPES),
    _option('blend_mode', 'ENUM', 'REPLACE', "Blend", "How the bake combines with the values the attribute "
           "already has (a new attribute takes the bake)", choices=BLEND_MODES),
    _option('channel', 'ENUM', 'RGB', "Channel", "Which channels take the bake; the others keep their values",
           choices=CHANNELS),
    _option('normalize', 'BOOL', False, "Normalize", "Scale the bake so that its largest magnitude is 1 (one factor "
           "for every object, reported), so that 8-bit colors keep the whole range"),
    _option('topology_modifiers', 'ENUM', 'BEFORE', "Topology Modifiers", "What a mesh gets whose modifiers change "
           "its topology, so that colors cannot be stored as it is evaluated", choices=TOPOLOGY_MODIFIERS),
    _option('overwrite', 'BOOL', False, "Overwrite", "Overwrite an existing attribute of that name that is not a "
           "color attribute of this domain and type", scene=False),
    _option('method', 'ENUM', 'REFERENCE', "Method", "How the Lambert cosine is computed",
           choices={method.identifier: (method.label, method.description) for method in METHODS.values()},
           bake_types=LIGHTING_ONLY, method=True, section='METHOD'),
    # Soft limits only: an out-of-range size must reach the kernel's check and be reported,
    # not be clamped silently.
    _option('table_size', 'INT', TABLE_SIZE.default, TABLE_SIZE.label, TABLE_SIZE.description,
           soft_minimum=TABLE_SIZE.minimum, soft_maximum=TABLE_SIZE.maximum, bake_types=LIGHTING_ONLY, method=True,
           table=True, section='METHOD'),
    _option('rounding', 'ENUM', ROUNDING.default, ROUNDING.label, ROUNDING.description,
           choices={mode: (mode.title(), description) for mode, description in ROUNDING.choices.items()},
           bake_types=LIGHTING_ONLY, method=True, table=True, section='METHOD'),
    _option('threads', 'INT', 0, "Threads", "Threads that share the work; 0 uses every core", minimum=0,
           soft_maximum=64, section='METHOD', preference=True),
)
METHOD_OPTIONS = tuple(option for option in OPTIONS if option.method)
PREFERENCE_OPTIONS = tuple(option for option in OPTIONS if option.preference)
ADDON_PACKAGE = __package__.rpartition('.')[0]   # the add-on's module: its preferences' id
SCENE_OPTIONS = tuple(option for option in OPTIONS if option.scene)
BYTE_NOTE = "Byte colors are sRGB and clamped to 0..1"


class LayoutRow(NamedTuple):
    """A row a panel draws: an option (enabled or greyed out; in the header or the body), or a note."""
    name: str = None
    enabled: bool = True
    note: str = None
    header: bool = False


def layout_rows(values, options=SCENE_OPTIONS, section=None):
    """What a panel draws for the owner of option ``values`` (the options of ``section``, or
    all), in the table's order, with a note after the color type when byte colors need a word."""
    rows = []
    for option in options:
        if section is not None and option.section != section:
            continue
        rows.append(LayoutRow(option.name, option.applies(values), header=option.header))
        if option.name == 'color_type' and values.color_type == 'BYTE_COLOR':
            rows.append(LayoutRow(note=BYTE_NOTE))
    return rows


def apply_preferences(context, scenes):
    """In a new file (never saved), each scene's options that were never set take the add-on
    preferences' defaults, where the add-on is enabled as one (Preferences > Add-ons); a saved
    file keeps what it has."""
    addon = context.preferences.addons.get(ADDON_PACKAGE)
    if addon is None or context.blend_data.filepath:
        return
    for scene in scenes:
        for option in PREFERENCE_OPTIONS:
            if not scene.lambert_bake.is_property_set(option.name):
                setattr(scene.lambert_bake, option.name, getattr(addon.preferences, option.name))


class _Settings:
    """What ``BakeSettings`` does besides holding its fields."""

    SHADOW_SAMPLES_MAX = SHADOW_SAMPLES_MAX
    AO_DISTANCE_DEFAULT = 10.0   # without a world: Blender's default AO distance

    @property
    def casts_rays(self):
        """Whether the bake casts rays: shadows (of lights and of the world), occlusion or bounces."""
        return self.shadows or self.bake_type == 'AO' or self.bounces_light

    @property
    def bounces_light(self):
        """Whether the bake has bounced light."""
        return self.bake_type == 'LIGHTING' and self.bounces > 0

    def check(self):
        """Raise BakeError for a setting no bake can use, as a light's NaN is refused."""
        for label, values in ((Message("intensity"), [self.intensity]), (Message("ambient colour"), self.ambient)):
            if not all(math.isfinite(value) for value in values):
                raise BakeError("The bake's {label} is not finite", label=label)
            if any(abs(value) > MAGNITUDE_LIMIT for value in values):
                raise BakeError("The bake's {label} is beyond {limit:g}", label=label, limit=MAX_MAGNITUDE)
        if not 0 <= self.bounces <= MAX_BOUNCES:
            raise BakeError("Bounces must be from 0 to {most}, not {bounces}", most=MAX_BOUNCES, bounces=self.bounces)
        if self.threads < 0:
            raise BakeError("Threads must be 0 (every core) or more, not {threads}", threads=self.threads)
        for label, samples in ((Message("Shadow samples"), self.shadow_samples),
                               (Message("World samples"), self.world_samples)):
            if not 1 <= samples <= self.SHADOW_SAMPLES_MAX:
                raise BakeError("{label} must be from 1 to {most:,}, not {samples}", label=label,
                                most=self.SHADOW_SAMPLES_MAX, samples=samples)
        for option in self.OPTIONS:
            value = getattr(self, option.name)
            # The kernel checks the method and its rounding, naming them its own way.
            if option.kind == 'ENUM' and not option.method and value not in option.choices:
                label = option.name.replace('_', ' ').capitalize()
                raise BakeError("{label} must be one of {choices}, not {value!r}", label=label,
                                choices=', '.join(option.choices), value=value)
        if not (math.isfinite(self.ao_distance) and 0.0 <= self.ao_distance <= MAGNITUDE_LIMIT):
            raise BakeError("The AO distance must be 0 (the world's) or a positive distance up to {limit:g}, not "
                            "{distance}", limit=MAX_MAGNITUDE, distance=self.ao_distance)

    def occlusion_distance(self, scene):
        """The AO bake's distance in world units: the option, or else the world's AO distance."""
        if self.ao_distance > 0.0:
            return self.ao_distance
        return scene.world.light_settings.distance if scene.world else self.AO_DISTANCE_DEFAULT

    @classmethod
    def from_properties(cls, owner):
        """Settings from any property owner that has (some of) these names as properties."""
        values = {option.name: getattr(owner, option.name) for option in cls.OPTIONS if hasattr(owner, option.name)}
        for option in cls.OPTIONS:   # a vector property reads as a bpy array
            if option.kind == 'COLOR' and option.name in values:
                values[option.name] = tuple(values[option.name])
        return cls(**values)


def settings_class(options):
    """The frozen record of ``options``' values, defaults from the table, with ``_Settings``' methods."""
    fields = [(option.name, object, field(default=option.default)) for option in options]
    return make_dataclass('BakeSettings', fields, bases=(_Settings,), frozen=True,
                          namespace={'OPTIONS': options, '__module__': __name__})


BakeSettings = settings_class(OPTIONS)
