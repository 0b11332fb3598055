# SPDX-License-Identifier: GPL-3.0-or-later
"""The soft lights' shapes, as Cycles defines them: what an element receives from each when
nothing stands in the way (in closed form), and stratified samples over each for shadows.

- ``Sphere``: a point or spot light of radius r > 0.  With Cycles' *Soft Falloff* (the
  default) it is a disk facing the element, of angular radius ``sin^2 s = r^2 / (r^2 + d^2)``;
  without it a sphere, ``sin^2 s = r^2 / d^2`` (an element inside it gets the full radiance).
- ``Cone``: a sun of angle > 0, a uniform cone of half the angle around its direction.
- ``Polygon``: an area light, square or rectangle (four corners) or disk or ellipse (a
  polygon of ``ELLIPSE_CORNERS`` corners of the same area), emitting on its -Z side only.

Unshadowed, a uniform cone gives ``E = L * cone_integral(cos t, sin^2 s)`` (the exact
integral of the cosine over the part of the cone above the horizon: Snyder's formula) and a
polygon ``E = L * polygon_integral`` (Lambert's formula, the polygon clipped to the element's
horizon).  With the radiance ``L`` of a light of power P (Normalize on) and the diffuse
``1 / pi``, the bake is ``P F / (4 pi^3 r^2)`` for a sphere, ``S F / (pi^2 sin^2 h)`` for a
sun of strength S and half angle h, ``P Phi / (pi^2 A)`` for an area light of area A.

Samples are the points of a 2D low-discrepancy set (the R2 sequence) rotated per element by
a hash of its position (a Cranley-Patterson rotation): deterministic, so an unchanged scene
bakes to the same colours, and decorrelated between neighbours, so that a penumbra shows no
bands.  Each sample carries the weight of its share of the unshadowed light; the shadow
fraction they estimate multiplies the exact unshadowed value, so an element that sees all
of a light gets exactly that value.
"""

import math

import numpy as np

ELLIPSE_CORNERS = 32
# The R2 sequence's steps: 1 / g and 1 / g^2, g the plastic number (Roberts 2018).
_PLASTIC = 1.324717957244746
_R2 = np.array([1.0 / _PLASTIC, 1.0 / _PLASTIC ** 2])


def unit_square_points(count):
    """``count`` points of [0, 1)^2, (2, count), spread evenly for any count."""
    return (0.5 + np.arange(count)[None, :] * _R2[:, None]) % 1.0


def _mix(h):
    """The MurmurHash3 finalizer on uint32 arrays: every input bit moves every output bit."""
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(0x85EBCA6B)
    h = h ^ (h >> np.uint32(13))
    h = h * np.uint32(0xC2B2AE35)
    return h ^ (h >> np.uint32(16))


def element_shifts(positions):
    """Two numbers in [0, 1) per element, (2, k), from a hash of its position's bits."""
    bits = np.ascontiguousarray(positions, np.float32).view(np.uint32)
    with np.errstate(over='ignore'):
        h = _mix(bits[0] ^ _mix(bits[1] ^ _mix(bits[2] + np.uint32(0x9E3779B9))))
        second = _mix(h ^ np.uint32(0x68E31DA4))
    return np.stack([h >> np.uint32(8), second >> np.uint32(8)]).astype(np.float32) / np.float32(1 << 24)


def rotated_points(count, positions):
    """The ``count`` sample points, rotated for each element: (2, count, k) in [0, 1)."""
    points = unit_square_points(count).astype(np.float32)
    return (points[:, :, None] + element_shifts(positions)[:, None, :]) % np.float32(1.0)


def concentric_disk(u, v):
    """Shirley and Chiu's map of the unit square onto the unit disk, keeping strata."""
    a, b = 2.0 * u - 1.0, 2.0 * v - 1.0
    first = np.abs(a) > np.abs(b)
    radius = np.where(first, a, b)
    with np.errstate(divide='ignore', invalid='ignore'):
        angle = np.where(first, (math.pi / 4) * (b / a), (math.pi / 2) - (math.pi / 4) * (a / b))
    angle = np.where((a == 0) & (b == 0), 0.0, angle)
    return radius * np.cos(angle), radius * np.sin(angle)


def _unit_columns(vectors):
    length = np.sqrt(np.einsum('i...,i...->...', vectors, vectors))
    return vectors / np.maximum(length, np.finfo(vectors.dtype).tiny), length


def _perpendicular_frame(axis):
    """Two unit vectors (3, k) perpendicular to the unit columns of ``axis`` and to each other."""
    helper = np.where(np.abs(axis[0]) < 0.9, 1.0, 0.0).astype(axis.dtype)
    other = np.stack([helper, 1.0 - helper, np.zeros_like(helper)])
    first, _ = _unit_columns(np.cross(axis, other, axis=0))
    return first, np.cross(axis, first, axis=0)


def cone_integral(cos_theta, sin2):
    """The integral of max(cos, 0) over a uniform cone of half-angle s (``sin2`` = sin^2 s)
    whose axis makes the angle t (``cos_theta``) with the normal: pi sin^2 s cos t when the
    cone is above the horizon, 0 below it, Snyder's formula across it, pi inside a sphere."""
    cos_theta = np.clip(cos_theta, -1.0, 1.0)
    sin2 = np.minimum(sin2, 1.0)
    s = np.sqrt(sin2)
    with np.errstate(divide='ignore', invalid='ignore'):
        x = np.sqrt(np.maximum(1.0 / sin2 - 1.0, 0.0))
        sin_theta = np.sqrt(np.maximum(1.0 - cos_theta * cos_theta, 0.0))
        y = np.clip(-x * cos_theta / sin_theta, -1.0, 1.0)
        q = sin_theta * np.sqrt(np.maximum(1.0 - y * y, 0.0))
        across = np.maximum((cos_theta * np.arccos(y) - x * q) * sin2 + np.arctan(q / x), 0.0)
    above = math.pi * sin2 * cos_theta
    value = np.where(cos_theta >= s, above, np.where(cos_theta <= -s, 0.0, across))
    return np.where(sin2 >= 1.0, math.pi, value).astype(cos_theta.dtype)


def polygon_integral(corners, positions, normals):
    """Lambert's formula: the integral of max(cos, 0) over the solid angle of a convex polygon
    (``corners`` (3, K), in order) seen from each point, the polygon clipped to the point's
    horizon; (k,).  The sign is the winding's: positive where the corners turn anticlockwise
    about the normal as the point sees them."""
    relative = corners[:, :, None] - positions[:, None, :]               # (3, K, k)
    heights = np.einsum('ik,ijk->jk', normals, relative)                 # (K, k)
    following = np.roll(relative, -1, axis=1)
    following_heights = np.roll(heights, -1, axis=0)
    above, next_above = heights >= 0.0, following_heights >= 0.0
    with np.errstate(divide='ignore', invalid='ignore'):
        t = np.where(above != next_above, heights / (heights - following_heights), 0.0)
    crossing = relative + (following - relative) * t[None]
    start = np.where(above[None], relative, crossing)
    end = np.where(next_above[None], following, crossing)
    total = np.where(above | next_above, _edge_terms(start, end, normals), 0.0).sum(axis=0)
    # The horizon's own edge, from where the polygon leaves the horizon to where it comes back.
    leaving = (above & ~next_above)[None]
    entering = (~above & next_above)[None]
    exit_point = np.where(leaving, crossing, 0.0).sum(axis=1)
    entry_point = np.where(entering, crossing, 0.0).sum(axis=1)
    clipped = leaving.any(axis=1)[0] & entering.any(axis=1)[0]
    total = total + np.where(clipped, _edge_terms(exit_point, entry_point, normals), 0.0)
    return (0.5 * total).astype(positions.dtype)


def _edge_terms(start, end, normals):
    """Each edge's angle times the cosine between the normal and the edge's plane."""
    cross = np.cross(start, end, axis=0)
    sine = np.sqrt(np.einsum('i...,i...->...', cross, cross))
    cosine = np.einsum('i...,i...->...', start, end)
    angle = np.arctan2(sine, cosine)
    normal = normals if start.ndim == 2 else normals[:, None, :]
    with np.errstate(divide='ignore', invalid='ignore'):
        projected = np.where(sine > 0.0, np.einsum('i...,i...->...', normal, cross) / sine, 0.0)
    return angle * projected


class Sphere:
    """A point or spot light of radius > 0; see the module's docstring."""

    def __init__(self, light, radius, soft_falloff):
        self.light, self.radius, self.soft_falloff = light, radius, soft_falloff
        self.attenuated = light.kind == 'SPOT'   # Cycles takes a spot's cone per direction

    def _towards(self, positions):
        axis, distance = _unit_columns(self.light.position - positions)
        if self.soft_falloff:
            sin2 = self.radius ** 2 / (self.radius ** 2 + distance * distance)
        else:
            with np.errstate(divide='ignore'):
                sin2 = np.minimum(self.radius ** 2 / (distance * distance), 1.0)
        return axis, distance, sin2

    def value(self, positions, normals):
        axis, _, sin2 = self._towards(positions)
        return cone_integral(np.einsum('ij,ij->j', normals, axis), sin2)

    def samples(self, positions, normals, count):
        """(directions (3, S, k), lengths (S, k), weights (S, k), attenuation (S, k) or None)
        of the rays to its ``count`` samples: a sample's share of the unshadowed light, and a
        spot's cone in its direction."""
        axis, distance, sin2 = self._towards(positions)
        u, v = rotated_points(count, positions)
        first, second = _perpendicular_frame(axis)
        if self.soft_falloff:   # points of the disk that faces the element
            x, y = concentric_disk(u, v)
            targets = (self.light.position[:, :, None] + self.radius * (x[None] * first[:, None] + y[None] * second[:, None])
                       - positions[:, None, :])
            directions, lengths = _unit_columns(targets)
        else:                    # directions of the cone the sphere fills
            cos_s = np.sqrt(1.0 - sin2)
            cos_a = 1.0 - u * (1.0 - cos_s)
            sin_a = np.sqrt(np.maximum(1.0 - cos_a * cos_a, 0.0))
            phi = 2.0 * math.pi * v
            directions = (cos_a * axis[:, None] + sin_a * np.cos(phi) * first[:, None]
                          + sin_a * np.sin(phi) * second[:, None])
            chord = np.sqrt(np.maximum(self.radius ** 2 - distance ** 2 * sin_a * sin_a, 0.0))
            lengths = np.maximum(distance * cos_a - chord, 0.0)
        weights = np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0)
        return directions, lengths, weights, self.light.cone_mask_of(directions) if self.attenuated else None


class Cone:
    """A sun of angle > 0; see the module's docstring."""

    attenuated = False

    def __init__(self, light, half_angle):
        self.light = light
        self.sin2 = math.sin(half_angle) ** 2
        self.cos_half = math.cos(half_angle)

    def value(self, positions, normals):
        cos_theta = np.einsum('ij,ij->j', normals, self.light.vector)
        return cone_integral(cos_theta, np.full_like(cos_theta, self.sin2))

    def samples(self, positions, normals, count):
        u, v = rotated_points(count, positions)
        axis = np.broadcast_to(self.light.vector, positions.shape)
        first, second = _perpendicular_frame(np.ascontiguousarray(axis))
        cos_a = 1.0 - u * (1.0 - self.cos_half)
        sin_a = np.sqrt(np.maximum(1.0 - cos_a * cos_a, 0.0))
        phi = 2.0 * math.pi * v
        directions = (cos_a * axis[:, None] + sin_a * np.cos(phi) * first[:, None]
                      + sin_a * np.sin(phi) * second[:, None])
        weights = np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0)
        return directions, np.full(weights.shape, np.inf, weights.dtype), weights, None   # to the scene's edge


class Polygon:
    """An area light; see the module's docstring.  ``axes`` (3, 2) are its X and Y edges
    (size and scale included), ``centre`` and ``emission`` (its -Z) columns (3, 1)."""

    def __init__(self, light, centre, axes, ellipse, spread):
        self.light, self.centre, self.axes, self.ellipse = light, centre, axes, ellipse
        self.emission = light.emission_axis
        if ellipse:   # a polygon of the ellipse's area
            step = 2.0 * math.pi / ELLIPSE_CORNERS
            grow = math.sqrt(step / math.sin(step))
            angles = step * np.arange(ELLIPSE_CORNERS)
            unit = 0.5 * grow * np.stack([np.cos(angles), np.sin(angles)])
        else:
            unit = np.array([[-0.5, 0.5, 0.5, -0.5], [-0.5, -0.5, 0.5, 0.5]])
        corners = centre.astype(np.float64) + axes.astype(np.float64) @ unit
        # Anticlockwise about the light's back (-emission): the lit side's integral is positive.
        turn = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 1])
        if turn @ -self.emission[:, 0] < 0.0:
            corners = corners[:, ::-1]
        self.corners = np.ascontiguousarray(corners, centre.dtype)
        half = spread / 2.0
        self.spread_tan = math.tan(half) if half < math.pi / 2 - 1e-6 else None
        self.spread_norm = (3.0 / half ** 3 if half <= 0.05 else 1.0 / (self.spread_tan - half)) \
            if self.spread_tan is not None else 1.0
        self.attenuated = self.spread_tan is not None

    def _lit_side(self, positions):
        return np.einsum('ij,ij->j', positions - self.centre, np.broadcast_to(self.emission, positions.shape)) > 0.0

    def value(self, positions, normals):
        return np.where(self._lit_side(positions), np.maximum(polygon_integral(self.corners, positions, normals), 0.0),
                        0.0).astype(positions.dtype)

    def samples(self, positions, normals, count):
        u, v = rotated_points(count, positions)
        if self.ellipse:
            x, y = concentric_disk(u, v)
            x, y = 0.5 * x, 0.5 * y
        else:
            x, y = u - 0.5, v - 0.5
        points = self.centre[:, :, None] + self.axes[:, :1, None] * x[None] + self.axes[:, 1:, None] * y[None]
        directions, lengths = _unit_columns(points - positions[:, None, :])
        emitted = np.maximum(-np.einsum('i,isk->sk', self.emission[:, 0], directions), 0.0)
        weights = np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0) * emitted
        with np.errstate(divide='ignore'):
            weights = weights / np.maximum(lengths * lengths, np.finfo(lengths.dtype).tiny)
        weights = np.where(self._lit_side(positions)[None], weights, 0.0).astype(positions.dtype)
        attenuation = None
        if self.attenuated:   # Cycles' spread: less light away from the axis
            tangent = np.sqrt(np.maximum(1.0 - emitted * emitted, 0.0)) / np.maximum(emitted, 1e-30)
            attenuation = np.maximum(self.spread_tan - tangent, 0.0) * self.spread_norm
        return directions, lengths, weights, attenuation
