# SPDX-License-Identifier: GPL-3.0-or-later
"""The light model shared by every method: which vector each light gives, and its falloff.
See docs/design.md."""

from dataclasses import dataclass
import math
from types import SimpleNamespace

import numpy as np

from . import light_shapes
from .errors import InputError, Message
from .geometry import IDENTITY, MAGNITUDE_LIMIT, MAX_MAGNITUDE
from .vectors import dot


SUN, POINT, SPOT, AREA = 'SUN', 'POINT', 'SPOT', 'AREA'
LIGHT_KINDS = (SUN, POINT, SPOT, AREA)

SUN_SCALE = 1.0 / math.pi
POINT_SCALE = 1.0 / (4.0 * math.pi ** 2)
AREA_SCALE = 1.0 / math.pi ** 2
_MAX_SPOT_SMOOTH = 1e30
FAR = 2.0 ** 40   # frame units from the meshes: beyond, their extent is below float32's precision


class NotRepresentable(InputError):
    """A light's value that float32 cannot hold or compute, raised before anything is written."""

    def __init__(self, template, element=None, **fields):
        super().__init__(template, **fields)
        self.element = element   # where it happened: within a chunk, then within the source


@dataclass(frozen=True)
class LightLinks:
    """A light-linking collection's objects (by any hashable key), as Cycles reads it: with
    included objects, only those, less the excluded; with excluded objects only, all but them."""
    included: frozenset = frozenset()
    excluded: frozenset = frozenset()

    def links(self, key):
        return key not in self.excluded and (not self.included or key in self.included)


@dataclass(frozen=True)
class Light:
    """One light in world space, in Blender's units.

    ``rgb`` is colour times power (watts; W/m^2 for a sun) with Blender's exposure,
    temperature and normalization already applied.  ``axes`` holds the light object's
    world X, Y and Z axes (scale included) as its three columns.
    """
    name: str
    kind: str
    rgb: tuple
    position: tuple = (0.0, 0.0, 0.0)
    axes: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    spot_size: float = math.pi / 4
    spot_blend: float = 0.15
    radius: float = 0.0          # point and spot: the soft radius
    soft_falloff: bool = True    # point and spot: Cycles' Soft Falloff (a disk), else a sphere
    angle: float = 0.0           # sun: the angular diameter
    shape: str = 'SQUARE'        # area: SQUARE, RECTANGLE, DISK or ELLIPSE
    size: tuple = (0.0, 0.0)     # area: along its X and Y, before the object's scale
    spread: float = math.pi      # area
    receivers: LightLinks = None   # light linking: the objects it lights (None: all)
    blockers: LightLinks = None    # shadow linking: the objects that stop it (None: all casters)
    shadow: bool = True            # Cast Shadow: off, nothing stops it

    def __post_init__(self):
        if self.kind not in LIGHT_KINDS:
            raise InputError("Light {light!r}: unknown type {kind!r}", light=self.name, kind=self.kind)
        fields = {Message('colour and power'): self.rgb, Message('rotation and scale'): self.axes,
                  Message('spot size'): self.spot_size, Message('spot blend'): self.spot_blend,
                  Message('radius'): self.radius, Message('angle'): self.angle, Message('size'): self.size,
                  Message('spread'): self.spread}
        if self.positional:   # a sun shines from where it is turned, wherever it stands
            fields[Message('location')] = self.position
        for label, value in fields.items():
            values = np.asarray(value, dtype=np.float64)
            if not np.all(np.isfinite(values)):
                raise InputError("Light {light!r}: its {label} is not finite", light=self.name, label=label)
            if np.any(np.abs(values) > MAGNITUDE_LIMIT):
                raise InputError("Light {light!r}: its {label} is beyond {limit:g}", light=self.name, label=label,
                                 limit=MAX_MAGNITUDE)
        if np.shape(self.rgb) != (3,) or np.shape(self.position) != (3,) or np.shape(self.axes) != (3, 3):
            raise InputError("Light {light!r}: rgb and position need 3 values, axes 3 x 3", light=self.name)

    @property
    def positional(self):
        return self.kind != SUN

    @property
    def soft(self):
        """Whether the light has a shape: a radius, an angle or an area."""
        if self.kind == SUN:
            return self.angle > 0.0
        if self.kind == AREA:
            return min(self.size) > 0.0
        return self.radius > 0.0

    def geometry(self):
        """Everything but the colour and power: what shadows depend on."""
        return (self.kind, self.position, self.axes, self.spot_size, self.spot_blend, self.radius,
                self.soft_falloff, self.angle, self.shape, self.size, self.spread, self.blockers, self.shadow)

    def prepare(self, dtype, intensity=1.0, frame=IDENTITY):
        return PreparedLight(self, dtype, intensity, frame)


def _unit(vector):
    length = math.sqrt(float(np.dot(vector, vector)))
    return vector / length if length > 0.0 else vector


def smoothstep(t, out, zeros, ones):
    """Cycles' ``smoothstepf``: 0 below 0, 1 above 1, ``3 t^2 - 2 t^3`` between."""
    np.maximum(t, zeros, out=out)
    np.minimum(out, ones, out=out)
    np.multiply(out, -2.0, out=t)
    np.add(t, 3.0, out=t)
    np.multiply(out, out, out=out)
    np.multiply(out, t, out=out)
    return out


class PreparedLight:
    """A light's constants in ``frame`` and the kernel's dtype, columns shaped (3, 1) to broadcast.

    ``scale`` is the light's rgb times its radiometric constant, the bake's intensity and,
    for a positional light, the frame's scale squared (its ``1 / d^2`` is taken in frame
    units).  A light beyond ``FAR`` is directional: ``positional`` is False and its falloff
    and mask are in ``scale``.
    """

    def __init__(self, light, dtype, intensity=1.0, frame=IDENTITY):
        self.name = light.name
        self.kind = light.kind
        self.geometry = light.geometry()   # what its shadows depend on
        self.receivers, self.blockers, self.shadow = light.receivers, light.blockers, light.shadow
        self.shape = None
        self.tiny = np.finfo(dtype).tiny
        axes = np.asarray(light.axes, dtype=np.float64)
        power = np.asarray(light.rgb, dtype=np.float64) * float(intensity)
        constant = {SUN: SUN_SCALE, POINT: POINT_SCALE, SPOT: POINT_SCALE, AREA: AREA_SCALE}[light.kind]
        if light.kind == AREA:
            self.emission_axis = _unit(-axes[:, 2]).astype(dtype).reshape(3, 1)
        if light.kind == SPOT:
            self._prepare_cone(light, axes, dtype)
        position = frame.point(light.position)
        offset = frame.from_centre(light.position)
        distance = math.sqrt(float(offset @ offset))
        self.positional = light.positional and distance <= FAR
        self.masked = self.positional and light.kind in (SPOT, AREA) and not light.soft
        if self.positional:
            self.position = position.astype(dtype).reshape(3, 1)
            # A soft light's closed form is dimensionless; a point's 1 / d^2 is in frame units.
            scale = power * (self._prepare_shape(light, axes, frame, dtype) if light.soft
                             else constant * frame.scale ** 2)
        else:
            direction = _unit(axes[:, 2] if light.kind == SUN else offset)
            self.vector = direction.astype(dtype).reshape(3, 1)
            self.vector_squared = np.sum(self.vector * self.vector, axis=0)
            scale = power * constant
            if light.positional:   # far: one falloff and one mask for every element
                scale = scale * self._far_factor(direction, distance, frame.scale, dtype)
            elif light.soft:
                self.shape = light_shapes.Cone(self, light.angle / 2.0)
                scale = power / (math.pi * math.sin(light.angle / 2.0)) ** 2
        with np.errstate(over='ignore'):
            self.scale = scale.astype(dtype).reshape(3, 1)
        if not np.all(np.isfinite(self.scale)):
            raise NotRepresentable("Light {light!r}: its power over this distance exceeds the largest float32 colour",
                                   light=self.name)

    def _prepare_shape(self, light, axes, frame, dtype):
        """A positional soft light's shape, and the factor its closed form needs, in world units."""
        if light.kind == AREA:
            edges = axes[:, :2] * np.asarray(light.size, np.float64)
            ellipse = light.shape in ('DISK', 'ELLIPSE')
            area = np.linalg.norm(edges[:, 0]) * np.linalg.norm(edges[:, 1]) * (math.pi / 4 if ellipse else 1.0)
            # Corners in float64: a light small beside its distance from the frame's origin
            # would lose its shape to float32's rounding of their coordinates.
            self.shape = light_shapes.Polygon(self, frame.point(light.position).reshape(3, 1), edges * frame.scale,
                                              ellipse, light.spread)
            return 1.0 / (math.pi ** 2 * area)
        self.shape = light_shapes.Sphere(self, np.dtype(dtype).type(light.radius * frame.scale), light.soft_falloff)
        return 1.0 / (4.0 * math.pi ** 3 * light.radius ** 2)

    def ray_to(self, positions, normals):
        """A hard light's one ray per element, as a soft light's samples: (directions (3, 1, k),
        lengths (1, k), shares (1, k): 1 where the light reaches the element)."""
        if self.positional:
            r = self.position - positions
            lengths = np.sqrt(np.einsum('ij,ij->j', r, r))
            directions = r / np.maximum(lengths, self.tiny)
            reaches = np.einsum('ij,ij->j', normals, directions) > 0.0
            if self.kind == SPOT:
                reaches &= self.cone_mask_of(directions) > 0.0
            elif self.kind == AREA:
                reaches &= -np.einsum('ij,i->j', directions, self.emission_axis[:, 0]) > 0.0
        else:
            directions = np.ascontiguousarray(np.broadcast_to(self.vector, positions.shape))
            lengths = np.full(positions.shape[1], np.inf, positions.dtype)
            reaches = np.einsum('ij,ij->j', normals, directions) > 0.0
        return directions[:, None], lengths[None], reaches[None].astype(positions.dtype)

    def cone_mask_of(self, directions):
        """A spot's cone at the directions ``directions`` (3, ...) towards the light."""
        flat = directions.reshape(3, -1)
        count = flat.shape[1]
        buffers = SimpleNamespace(cone=np.empty((3, count), flat.dtype), cone_len=np.empty(count, flat.dtype),
                                  mask=np.empty(count, flat.dtype),
                                  constant=lambda value: np.full(count, value, flat.dtype))
        return self._cone_mask(flat, buffers).reshape(directions.shape[1:]).copy()

    def _far_factor(self, direction, distance, frame_scale, dtype):
        """A far light's falloff and mask, the same at every element: ``mask / d^2``."""
        one = SimpleNamespace(cone=np.empty((3, 1), dtype), cone_len=np.empty(1, dtype), mask=np.empty(1, dtype),
                              constant=lambda value: np.full(1, value, dtype))
        self.masked = self.kind in (SPOT, AREA)
        mask = self.mask(np.ones(1, dtype), direction.astype(dtype).reshape(3, 1), np.ones(1, dtype), one)
        self.masked = False
        return float(mask[0]) * (frame_scale / distance) ** 2

    def _prepare_cone(self, light, axes, dtype):
        # Cycles' spot frame: each axis divided by its squared length, Z flipped to the beam;
        # scaled to a largest entry of 1, which changes no cone cosine, for float32's range.
        squared = np.maximum(np.sum(axes * axes, axis=0), np.finfo(np.float64).tiny)
        frame = (axes / squared).T
        frame[2] *= -1.0
        self.cone_frame = (frame / max(np.max(np.abs(frame)), np.finfo(np.float64).tiny)).astype(dtype)
        cos_half = math.cos(light.spot_size / 2.0)
        width = (1.0 - cos_half) * light.spot_blend
        smooth = min(1.0 / width, _MAX_SPOT_SMOOTH) if width > 0.0 else _MAX_SPOT_SMOOTH
        self.cos_half = np.dtype(dtype).type(cos_half)
        self.smooth = np.dtype(dtype).type(smooth)

    def light_vector(self, positions, lw):
        """The vector from each point towards the light, and its squared length; refuses a
        point closer than float32 can measure, unless it is on the light."""
        if not self.positional:
            return self.vector, self.vector_squared
        r = np.subtract(self.position, positions, out=lw.r)
        rr = dot(r, r, lw.rr)
        if rr.min() < self.tiny:
            unmeasurable = (rr < self.tiny) & np.any(r != 0.0, axis=0)
            if unmeasurable.any():
                raise NotRepresentable("Light {light!r}: it is closer to a vertex than float32 can measure "
                                       "(about 1e-19 of the baked meshes' size), but not on it",
                                       int(np.argmax(unmeasurable)), light=self.name)
        return r, rr

    def falloff(self, rr, lw):
        """The inverse-square law's denominator, ``d^2`` (at least the smallest normal float,
        so that a point on the light divides 0 by a number); None for a directional light.

        A kernel divides by it along with its own normalization, in one pass.
        """
        if not self.positional:
            return None
        return np.maximum(rr, lw.constant(self.tiny), out=lw.falloff)

    def mask(self, value, r, falloff, lw):
        """Multiply ``value`` in place by a spot's cone or an area light's emitter cosine."""
        if not self.masked:
            return value
        if self.kind == SPOT:
            np.multiply(value, self._cone_mask(r, lw), out=value)
        elif self.kind == AREA:
            np.multiply(value, self._emitter_cosine(r, falloff, lw), out=value)
        return value

    def _cone_mask(self, r, lw):
        local = lw.cone
        for row in range(3):
            dot(r, self.cone_frame[row].reshape(3, 1), local[row])
        # r points at the light, the beam away from it: the cone cosine takes -r.
        length = dot(local, local, lw.cone_len)
        np.sqrt(length, out=length)
        np.add(length, self.tiny, out=length)
        cos_cone = np.divide(local[2], length, out=length)
        np.negative(cos_cone, out=cos_cone)
        np.subtract(cos_cone, self.cos_half, out=cos_cone)
        np.multiply(cos_cone, self.smooth, out=cos_cone)
        return smoothstep(cos_cone, lw.mask, lw.constant(0.0), lw.constant(1.0))

    def _emitter_cosine(self, r, falloff, lw):
        cos_emitter = dot(r, self.emission_axis, lw.mask)
        length = np.sqrt(falloff, out=lw.cone_len)
        np.divide(cos_emitter, length, out=cos_emitter)
        np.negative(cos_emitter, out=cos_emitter)
        return np.maximum(cos_emitter, lw.constant(0.0), out=cos_emitter)
