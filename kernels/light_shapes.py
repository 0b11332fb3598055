# SPDX-License-Identifier: GPL-3.0-or-later
"""The soft lights' shapes, as Cycles defines them (``Sphere``, ``Cone``, ``Polygon``): what an
element receives from each when nothing stands in the way (in closed form), and stratified
samples over each for shadows.  See docs/design.md."""

import math

import numpy as np

ELLIPSE_CORNERS = 32
FAR_POLYGON = 1e4
SPREAD_ANGLES, SPREAD_RADII = 32, 8   # the spread's quadrature: around the foot point, and out from it
SPREAD_CHUNK = 2048                   # elements at once in it
COLLIMATED = 1e-4                     # half a spread narrower than this (radians): straight down
# The R2 sequence's steps: 1 / g and 1 / g^2, g the plastic number (Roberts 2018).
_PLASTIC = 1.324717957244746
_R2 = np.array([1.0 / _PLASTIC, 1.0 / _PLASTIC ** 2])


def unit_square_points(count):
    """``count`` points of [0, 1)^2, (2, count), spread evenly for any count."""
    return (0.5 + np.arange(count)[None, :] * _R2[:, None]) % 1.0


def mix_bits(h):
    """The MurmurHash3 finalizer on uint32 arrays: every input bit moves every output bit."""
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(0x85EBCA6B)
    h = h ^ (h >> np.uint32(13))
    h = h * np.uint32(0xC2B2AE35)
    return h ^ (h >> np.uint32(16))


def element_shifts(positions, seed=0):
    """Two numbers in [0, 1) per element, (2, k), from a hash of its position's bits (another
    ``seed``, other numbers, independent of the first)."""
    bits = np.ascontiguousarray(positions, np.float32).view(np.uint32)
    with np.errstate(over='ignore'):
        h = mix_bits(bits[0] ^ mix_bits(bits[1] ^ mix_bits(bits[2] + np.uint32(0x9E3779B9 + seed))))
        second = mix_bits(h ^ np.uint32(0x68E31DA4))
    return np.stack([h >> np.uint32(8), second >> np.uint32(8)]).astype(np.float32) / np.float32(1 << 24)


def rotated_points(count, positions, seed=0):
    """The ``count`` sample points, rotated for each element: (2, count, k) in [0, 1)."""
    return shifted(unit_square_points(count).astype(np.float32)[:, :, None],
                   element_shifts(positions, seed)[:, None, :])


def shifted(points, shifts):
    """Points (2, ...) of the unit square moved by ``shifts`` (broadcast), wrapping around."""
    moved = points + shifts
    moved -= moved >= 1.0   # both in [0, 1): the remainder of 1, exactly, and cheaper
    return moved


def concentric_disk(u, v):
    """Shirley and Chiu's map of the unit square onto the unit disk, keeping strata."""
    a, b = 2.0 * u - 1.0, 2.0 * v - 1.0
    first = np.abs(a) > np.abs(b)
    radius = np.where(first, a, b)
    with np.errstate(divide='ignore', invalid='ignore'):
        angle = np.where(first, (math.pi / 4) * (b / a), (math.pi / 2) - (math.pi / 4) * (a / b))
    angle = np.where((a == 0) & (b == 0), 0.0, angle)
    return radius * np.cos(angle), radius * np.sin(angle)


def _normalized(weights):
    """Weights (S, k) as shares of 1 per element (all 0 where they add up to 0)."""
    total = weights.sum(axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(total > 0.0, weights / total, 0.0).astype(weights.dtype)


def unit_columns(vectors):
    length = np.sqrt(np.einsum('i...,i...->...', vectors, vectors))
    return vectors / np.maximum(length, np.finfo(vectors.dtype).tiny), length


def perpendicular_frame(axis):
    """Two unit vectors (3, k) perpendicular to the unit columns of ``axis`` and to each other."""
    helper = np.where(np.abs(axis[0]) < 0.9, 1.0, 0.0).astype(axis.dtype)
    other = np.stack([helper, 1.0 - helper, np.zeros_like(helper)])
    first, _ = unit_columns(np.cross(axis, other, axis=0))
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
    (``corners`` (3, K), in order, or one per point (3, K, k)) seen from each point, the
    polygon clipped to the point's horizon; (k,).  The sign is the winding's: positive where
    the corners turn anticlockwise about the normal as the point sees them."""
    relative = (corners if corners.ndim == 3 else corners[:, :, None]) - positions[:, None, :]   # (3, K, k)
    heights = np.einsum('ik,ijk->jk', normals, relative)                 # (K, k)
    total = np.empty(positions.shape[1], np.float64)
    across = (heights < 0.0).any(axis=0)
    whole = ~across   # most points see all of the light above their horizon: no clipping
    if whole.all():
        total[:] = _whole_polygon(relative, normals)
    else:
        total[whole] = _whole_polygon(relative[:, :, whole], normals[:, whole])
        total[across] = _clipped_polygon(relative[:, :, across], heights[:, across], normals[:, across])
    return (0.5 * total).astype(positions.dtype)


def _whole_polygon(relative, normals):
    return _edge_terms(relative, np.roll(relative, -1, axis=1), normals).sum(axis=0)


def _clipped_polygon(relative, heights, normals):
    """Twice the integral, for points whose horizon cuts the polygon."""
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
    return total + np.where(clipped, _edge_terms(exit_point, entry_point, normals), 0.0)


def _edge_terms(start, end, normals):
    """Each edge's angle times the cosine between the normal and the edge's plane."""
    cross = np.stack([start[1] * end[2] - start[2] * end[1], start[2] * end[0] - start[0] * end[2],
                      start[0] * end[1] - start[1] * end[0]])   # np.cross's axis handling costs twice this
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
        axis, distance = unit_columns(self.light.position - positions)
        if self.soft_falloff:
            sin2 = self.radius ** 2 / (self.radius ** 2 + distance * distance)
        else:
            with np.errstate(divide='ignore'):
                sin2 = np.minimum(self.radius ** 2 / (distance * distance), 1.0)
        return axis, distance, sin2

    def value(self, positions, normals):
        axis, _, sin2 = self._towards(positions.astype(np.float64))
        return cone_integral(np.einsum('ij,ij->j', normals.astype(np.float64), axis), sin2).astype(positions.dtype)

    def samples(self, positions, normals, count):
        """(directions (3, S, k), lengths (S, k), shares (S, k)) of the rays to its ``count``
        samples; a spot's cone is taken in each sample's direction."""
        axis, distance, sin2 = self._towards(positions)
        u, v = rotated_points(count, positions)
        first, second = perpendicular_frame(axis)
        if self.soft_falloff:   # points of the disk that faces the element
            x, y = concentric_disk(u, v)
            targets = (self.light.position[:, :, None] + self.radius * (x[None] * first[:, None] + y[None] * second[:, None])
                       - positions[:, None, :])
            directions, lengths = unit_columns(targets)
        else:                    # directions of the cone the sphere fills
            cos_s = np.sqrt(1.0 - sin2)
            cos_a = 1.0 - u * (1.0 - cos_s)
            sin_a = np.sqrt(np.maximum(1.0 - cos_a * cos_a, 0.0))
            phi = 2.0 * math.pi * v
            directions = (cos_a * axis[:, None] + sin_a * np.cos(phi) * first[:, None]
                          + sin_a * np.sin(phi) * second[:, None])
            chord = np.sqrt(np.maximum(self.radius ** 2 - distance ** 2 * sin_a * sin_a, 0.0))
            lengths = np.maximum(distance * cos_a - chord, 0.0)
        shares = _normalized(np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0))
        return directions, lengths, shares * self.light.cone_mask_of(directions) if self.attenuated else shares


class Cone:
    """A sun of angle > 0; see the module's docstring."""

    attenuated = False

    def __init__(self, light, half_angle):
        self.light = light
        self.sin2 = math.sin(half_angle) ** 2
        self.cos_half = math.cos(half_angle)

    def value(self, positions, normals):
        cos_theta = np.einsum('ij,ij->j', normals.astype(np.float64), self.light.vector.astype(np.float64))
        return cone_integral(cos_theta, np.full_like(cos_theta, self.sin2)).astype(positions.dtype)

    def samples(self, positions, normals, count):
        u, v = rotated_points(count, positions)
        axis = np.broadcast_to(self.light.vector, positions.shape)
        first, second = perpendicular_frame(np.ascontiguousarray(axis))
        cos_a = 1.0 - u * (1.0 - self.cos_half)
        sin_a = np.sqrt(np.maximum(1.0 - cos_a * cos_a, 0.0))
        phi = 2.0 * math.pi * v
        directions = (cos_a * axis[:, None] + sin_a * np.cos(phi) * first[:, None]
                      + sin_a * np.sin(phi) * second[:, None])
        shares = _normalized(np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0))
        return directions, np.full(shares.shape, np.inf, shares.dtype), shares   # rays to the scene's edge


class Polygon:
    """An area light; see the module's docstring.  ``axes`` (3, 2) are its X and Y edges
    (size and scale included) and ``centre`` its centre (3, 1), float64; ``emission`` its -Z."""

    def __init__(self, light, centre, axes, ellipse, spread):
        self.light, self.centre, self.axes, self.ellipse = light, centre, axes, ellipse
        self.emission = light.emission_axis.astype(np.float64)
        if ellipse:   # a polygon of the ellipse's area
            step = 2.0 * math.pi / ELLIPSE_CORNERS
            grow = math.sqrt(step / math.sin(step))
            angles = step * np.arange(ELLIPSE_CORNERS)
            unit = 0.5 * grow * np.stack([np.cos(angles), np.sin(angles)])
        else:
            unit = np.array([[-0.5, 0.5, 0.5, -0.5], [-0.5, -0.5, 0.5, 0.5]])
        corners = centre + axes @ unit
        # Anticlockwise about the light's back (-emission): the lit side's integral is positive.
        turn = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 1])
        if turn @ -self.emission[:, 0] < 0.0:
            corners = corners[:, ::-1]
        self.corners = np.ascontiguousarray(corners)
        edges = np.linalg.norm(axes, axis=0)
        self.extent = float(edges.max())
        self.area = float(edges[0] * edges[1]) * (math.pi / 4 if ellipse else 1.0)
        half = spread / 2.0
        self.spread_tan = math.tan(half) if half < math.pi / 2 - 1e-6 else None
        self.spread = self.spread_tan is not None
        # Narrower than this, the spread's light is the limit Cycles tends to: straight along -Z.
        self.collimated = half < COLLIMATED
        self.spread_norm = 1.0 if not self.spread or self.collimated else \
            3.0 / half ** 3 if half <= 0.05 else 1.0 / (self.spread_tan - half)
        self.attenuated = False   # the spread is in the value: without shadows, nothing is sampled

    def _lit_side(self, positions):
        return np.einsum('ij,ij->j', positions - self.centre, np.broadcast_to(self.emission, positions.shape)) > 0.0

    def value(self, positions, normals):
        points, normals64 = positions.astype(np.float64), normals.astype(np.float64)
        towards = self.centre - points
        distance = np.sqrt(np.einsum('ij,ij->j', towards, towards))
        far = distance > FAR_POLYGON * self.extent
        with np.errstate(divide='ignore', invalid='ignore'):
            cos_r = np.maximum(np.einsum('ij,ij->j', normals64, towards) / distance, 0.0)
            cos_e = np.maximum(-np.einsum('ij,ij->j', towards, self.emission) / distance, 0.0)
            far_field = self.area * cos_r * cos_e / (distance * distance)
        if self.collimated:
            near = far_field = self._collimated_value(points, normals64)
        elif self.spread:
            tangent = np.sqrt(np.maximum(1.0 - cos_e * cos_e, 0.0)) / np.maximum(cos_e, 1e-30)
            far_field = far_field * self.spread_norm * np.maximum(self.spread_tan - tangent, 0.0)
            near = self._spread_value(points, normals64)
        else:
            near = polygon_integral(self.corners, points, normals64)
        integral = np.maximum(np.where(far, far_field, near), 0.0)
        return np.where(self._lit_side(points), integral, 0.0).astype(positions.dtype)

    def _plane(self):
        """The light's plane: an orthonormal basis of it (3, 2), its corners there (2, K),
        anticlockwise, and their edges' outward normals (2, K) and offsets (K,), inside where
        ``outward.T @ x <= offsets`` (a mirrored or sheared light's too)."""
        first = self.axes[:, 0] - self.emission[:, 0] * (self.axes[:, 0] @ self.emission[:, 0])
        first = first / max(np.linalg.norm(first), np.finfo(np.float64).tiny)
        units = np.stack([first, np.cross(self.emission[:, 0], first)], axis=1)
        corners = units.T @ (self.corners - self.centre)
        following = np.roll(corners, -1, axis=1)
        if np.sum(corners[0] * following[1] - following[0] * corners[1]) < 0.0:   # clockwise there
            corners = corners[:, ::-1]
            following = np.roll(corners, -1, axis=1)
        outward = np.stack([following[1] - corners[1], corners[0] - following[0]])
        return units, corners, outward, np.einsum('ik,ik->k', outward, corners)

    def _collimated_value(self, points, normals):
        """A spread of 0's value (k,): ``pi cos`` towards the light where the element's foot
        point is on it, 0 elsewhere (the limit of the spread's integral)."""
        units, _, outward, offsets = self._plane()
        inside = np.all(outward.T @ (units.T @ (points - self.centre)) <= offsets[:, None], axis=0)
        return math.pi * np.maximum(-normals.T @ self.emission[:, 0], 0.0) * inside

    def _spread_value(self, points, normals):
        """The spread's value (k,): ``integral of cos cos_e N max(0, tan h - tan a) / d^2 dA``
        over the light, in polar coordinates about each element's foot point (see the module)."""
        units, corners, outward, offsets = self._plane()
        # Only elements in front whose disk reaches the light: beyond an edge by less than its radius.
        height = np.einsum('ik,i->k', points - self.centre, self.emission[:, 0])
        beyond = ((outward.T @ (units.T @ (points - self.centre)) - offsets[:, None])
                  / np.linalg.norm(outward, axis=0)[:, None]).max(axis=0)
        reached = np.flatnonzero((height > 0.0) & (beyond < height * self.spread_tan))
        out = np.zeros(points.shape[1], np.float64)
        for start in range(0, len(reached), SPREAD_CHUNK):
            part = reached[start:start + SPREAD_CHUNK]
            out[part] = self._spread_chunk(points[:, part], normals[:, part], units, corners, outward, offsets)
        return out

    def _spread_chunk(self, points, normals, units, corners, outward, offsets):
        emission = self.emission[:, 0]
        height = np.einsum('ik,i->k', points - self.centre, emission)
        foot = units.T @ (points - self.centre)                                # (2, k)
        angles, angle_weights = self._foot_angles(foot, corners, outward, offsets)   # (k, A) each
        across = np.stack([np.cos(angles), np.sin(angles)])                     # (2, k, A)
        facing = np.einsum('ik,ij->jk', normals, units)                         # (2, k): the normal along the axes
        # Where each direction's line leaves and enters the light: its convex edges' half-planes.
        along = np.einsum('ie,ika->eka', outward, across)
        room = (offsets[:, None] - outward.T @ foot)[:, :, None]
        with np.errstate(divide='ignore', invalid='ignore'):
            bound = room / along
        inf = np.inf
        start = np.maximum(np.where(along < 0.0, bound, -inf).max(axis=0), 0.0)
        stop = np.minimum(np.where(along > 0.0, bound, inf).min(axis=0), (height * self.spread_tan)[:, None])
        blocked = np.any((along == 0.0) & (room < 0.0), axis=0)
        length = np.where(blocked, 0.0, np.maximum(stop - start, 0.0))
        nodes, node_weights = np.polynomial.legendre.leggauss(SPREAD_RADII)
        radii = start[..., None] + length[..., None] * (nodes + 1.0) / 2.0     # (k, A, R)
        lift = np.einsum('i,ik->k', emission, normals)[:, None, None]
        cos_r = np.maximum(radii * np.einsum('ik,ika->ka', facing, across)[..., None] - height[:, None, None] * lift, 0.0)
        h = np.maximum(height, np.finfo(np.float64).tiny)[:, None, None]
        squared = radii * radii + h * h
        attenuation = self.spread_norm * np.maximum(self.spread_tan - radii / h, 0.0)
        integrand = cos_r * h * attenuation * radii / (squared * squared)
        radial = (integrand * node_weights).sum(axis=2) * length / 2.0
        return (radial * angle_weights).sum(axis=1)

    @staticmethod
    def _foot_angles(foot, corners, outward, offsets):
        """Directions about each foot point (k, A) and their weights, Gauss-Legendre over arcs
        of the whole turn (from inside the light) or of the angle the light spans (from
        outside): a rectangle's arcs go from corner to corner, where its edge, and so the
        integrand, turns; an ellipse's polygon, which turns a little at every corner, is one arc."""
        count = corners.shape[1]
        inside = np.all(outward.T @ foot <= offsets[:, None], axis=0)
        towards = corners[:, None, :] - foot[:, :, None]                       # (2, k, K)
        middle = np.arctan2(*(corners.mean(axis=1)[:, None] - foot)[::-1])
        turn = np.sort((np.arctan2(towards[1], towards[0]) - middle[:, None] + math.pi) % (2.0 * math.pi) - math.pi,
                       axis=1)
        if count > 4:
            turn = turn[:, [0, -1]]
        # Inside, the arcs go round from each corner to the next, the last to the first again.
        starts = np.where(inside[:, None], turn, np.concatenate([turn[:, :1], turn[:, :-1]], axis=1))
        ends = np.where(inside[:, None], np.concatenate([turn[:, 1:], turn[:, :1] + 2.0 * math.pi], axis=1),
                        np.concatenate([turn[:, :1], turn[:, 1:]], axis=1))
        nodes, weights = np.polynomial.legendre.leggauss(SPREAD_ANGLES // turn.shape[1])
        half = (ends - starts)[:, :, None] / 2.0                                # (k, arcs, 1)
        angles = middle[:, None, None] + starts[:, :, None] + half * (nodes + 1.0)
        return angles.reshape(len(middle), -1), (half * weights).reshape(len(middle), -1)

    def samples(self, positions, normals, count):
        """Rays to samples of the light (or of its spread's disk), worked out in float64."""
        dtype = positions.dtype
        positions, normals = positions.astype(np.float64), normals.astype(np.float64)
        directions, lengths, shares = self._samples(positions, normals, count)
        return directions.astype(dtype), lengths.astype(dtype), shares.astype(dtype)

    def _samples(self, positions, normals, count):
        u, v = rotated_points(count, positions)
        if self.ellipse:
            x, y = concentric_disk(u, v)
            x, y = 0.5 * x, 0.5 * y
        else:
            x, y = u - 0.5, v - 0.5
        lit = self._lit_side(positions)[None]
        if self.spread:
            return self._spread_samples(positions, normals, u, v, x, y, lit)
        points = self.centre[:, :, None] + self.axes[:, :1, None] * x[None] + self.axes[:, 1:, None] * y[None]
        directions, lengths, weights = self._towards(points, positions, normals)
        return directions, lengths, np.where(lit, _normalized(weights), 0.0)

    def _towards(self, points, positions, normals):
        """Rays to points (3, S, k) of the light, and each point's cos cos_e / d^2."""
        directions, lengths = unit_columns(points - positions[:, None, :])
        self._emitted = np.maximum(-np.einsum('i,isk->sk', self.emission[:, 0], directions), 0.0)
        weights = np.maximum(np.einsum('ik,isk->sk', normals, directions), 0.0) * self._emitted
        with np.errstate(divide='ignore'):
            return directions, lengths, weights / np.maximum(lengths * lengths, np.finfo(lengths.dtype).tiny)

    def _spread_samples(self, positions, normals, u, v, x, y, lit):
        """Samples of the spread's disk around each element's foot point (of the light where
        the light is smaller), shares of the shadow's fraction."""
        height = np.einsum('ij,ij->j', positions - self.centre, np.broadcast_to(self.emission, positions.shape))
        foot = positions - self.emission * height
        radius = np.maximum(height, 0.0) * self.spread_tan
        edges = np.linalg.norm(self.axes, axis=0)
        light_area = edges[0] * edges[1] * (math.pi / 4 if self.ellipse else 1.0)
        on_disk = (math.pi * radius * radius < light_area)[None]
        dx, dy = concentric_disk(u, v)
        units = self.axes / np.maximum(edges, np.finfo(edges.dtype).tiny)
        disk_points = foot[:, None, :] + radius * (units[:, :1, None] * dx[None] + units[:, 1:, None] * dy[None])
        light_points = self.centre[:, :, None] + self.axes[:, :1, None] * x[None] + self.axes[:, 1:, None] * y[None]
        points = np.where(on_disk[None], disk_points, light_points)
        directions, lengths, weights = self._towards(points, positions, normals)
        local = np.einsum('ij,isk->jsk', units, points - self.centre[:, :, None]) / edges[:, None, None]
        inside = (4.0 * (local[0] ** 2 + local[1] ** 2) <= 1.0) if self.ellipse else \
            (np.abs(local[0]) <= 0.5) & (np.abs(local[1]) <= 0.5)
        tangent = np.sqrt(np.maximum(1.0 - self._emitted ** 2, 0.0)) / np.maximum(self._emitted, 1e-30)
        attenuation = 1.0 if self.collimated else np.maximum(self.spread_tan - tangent, 0.0)
        shares = _normalized(weights * attenuation * inside)
        return directions, lengths, np.where(lit, shares, 0.0)
