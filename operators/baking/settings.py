# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake's settings as a plain record: what every entry point hands to the engine.

The operator, the scene's settings, live relighting and the command line all build a
``BakeSettings`` and give it to ``pipeline.bake``; the Blender properties that edit it
(``operators/options.py``) take their defaults from here.
"""

from dataclasses import dataclass
import math

from ...kernels.geometry import MAGNITUDE_LIMIT, MAX_MAGNITUDE
from ...kernels.methods import ROUNDING, TABLE_SIZE
from .errors import BakeError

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
    shadows: bool = True
    shadow_samples: int = 16
    bake_type: str = 'LIGHTING'
    world: bool = True
    world_samples: int = 64
    ao_distance: float = 0.0   # 0: the world's AO distance
    blend_mode: str = 'REPLACE'
    channel: str = 'RGB'
    normalize: bool = False
    topology_modifiers: str = 'BEFORE'

    SHADOW_SAMPLES_MAX = 4096
    AO_DISTANCE_DEFAULT = 10.0   # without a world: Blender's default AO distance

    @property
    def casts_rays(self):
        """Whether the bake casts rays: shadows (of lights and of the world) or occlusion."""
        return self.shadows or self.bake_type == 'AO'

    def check(self):
        """Raise BakeError for a setting no bake can use, as a light's NaN is refused."""
        for label, values in (("intensity", [self.intensity]), ("ambient colour", self.ambient)):
            if not all(math.isfinite(value) for value in values):
                raise BakeError(f"The bake's {label} is not finite")
            if any(abs(value) > MAGNITUDE_LIMIT for value in values):
                raise BakeError(f"The bake's {label} is beyond {MAX_MAGNITUDE:g}")
        if self.threads < 0:
            raise BakeError(f"Threads must be 0 (every core) or more, not {self.threads}")
        for label, samples in (("Shadow", self.shadow_samples), ("World", self.world_samples)):
            if not 1 <= samples <= self.SHADOW_SAMPLES_MAX:
                raise BakeError(f"{label} samples must be from 1 to {self.SHADOW_SAMPLES_MAX:,}, not {samples}")
        for label, value, choices in (("Bake type", self.bake_type, BAKE_TYPES),
                                      ("Blend mode", self.blend_mode, BLEND_MODES), ("Channel", self.channel, CHANNELS),
                                      ("Topology modifiers", self.topology_modifiers, TOPOLOGY_MODIFIERS)):
            if value not in choices:
                raise BakeError(f"{label} must be one of {', '.join(choices)}, not {value!r}")
        if not (math.isfinite(self.ao_distance) and 0.0 <= self.ao_distance <= MAGNITUDE_LIMIT):
            raise BakeError(f"The AO distance must be 0 (the world's) or a positive distance up to "
                            f"{MAX_MAGNITUDE:g}, not {self.ao_distance}")

    def occlusion_distance(self, scene):
        """The AO bake's distance in world units: the option, or else the world's AO distance."""
        if self.ao_distance > 0.0:
            return self.ao_distance
        return scene.world.light_settings.distance if scene.world else self.AO_DISTANCE_DEFAULT

    @classmethod
    def from_properties(cls, owner):
        """Settings from any property owner that has (some of) these names as properties."""
        values = {name: getattr(owner, name) for name in cls.__dataclass_fields__ if hasattr(owner, name)}
        values['ambient'] = tuple(values.get('ambient', cls.ambient))
        return cls(**values)
