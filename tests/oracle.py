# SPDX-License-Identifier: GPL-3.0-or-later
"""The float64 oracle: what a bake should give, from Blender's data, in float64, without the
package.  Blender stores positions, normals and matrices in float32; everything after that
is float64 here.

``tolerance`` says how far a float32 bake may honestly be from it: float32 positions are
relative to the meshes (the bake's frame), so the light vector is known to a few float32
roundings of the meshes' size and of the light's distance from them.
"""

import math

import bpy
import numpy as np

EPS32 = float(np.finfo(np.float32).eps)
FLOAT32_MAX = float(np.finfo(np.float32).max)
FLOAT32_TINY = float(np.finfo(np.float32).tiny)


def table_bound(method, size, rounding):
    """Largest relative error of alpha that the table's spacing h allows.

    INTEGRATED: one root of a key k in [1, 3], read at an entry k_i; alpha scales by
    sqrt(k / k_i).  SQRT_TABLE: two roots of keys within delta of 1 (unit vectors after
    float32 rounding), alpha scales by the product of the two ratios.
    """
    h = 2.0 / (size - 1)
    if method == 'INTEGRATED':
        if rounding == 'TRUNCATE':
            return math.sqrt(1.0 + h) - 1.0           # k_i <= k < k_i + h, k_i >= 1
        return 1.0 - math.sqrt(1.0 - h / 2.0)         # |k - k_i| <= h / 2, k_i >= 1
    k = 1.0 - 1e-6
    if rounding == 'TRUNCATE':
        return k / (k - h) - 1.0                       # k - h < k_i <= k, twice
    return max(k / (k - h / 2.0) - 1.0, 1.0 - k / (k + h / 2.0))


# FAST_RSQRT: two reciprocal roots, each at most 0.175 % low (derived in test_kernels).
FAST_RSQRT_BOUND = 2 * 0.00176 + 0.00176 ** 2


def method_bound(method, size=2001, rounding='TRUNCATE'):
    """The largest relative error of a method's cosine, against eq. 1."""
    if method == 'REFERENCE':
        return 0.0
    if method == 'FAST_RSQRT':
        return FAST_RSQRT_BOUND
    return table_bound(method, size, rounding)


def _read(collection, field, count, width, dtype=np.float32):
    values = np.empty(count * width, dtype)
    collection.foreach_get(field, values)
    return values.reshape(count, width) if width > 1 else values


def world_elements(obj, domain='POINT', with_faces=False):
    """World positions (E, 3) and unit normals of the evaluated mesh's elements, float64, and
    each position's float32 rounding scale: the sizes of the terms that make it (|M co| and
    the translation), relative to a world origin at 0; ``with_faces``: and each element's
    face normal (a vertex's: its own), below which Cycles takes no hard light."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.data
    matrix = np.array(evaluated.matrix_world, np.float64)
    positions = _read(mesh.attributes['position'].data, 'vector', len(mesh.vertices), 3).astype(np.float64)
    if domain == 'POINT':
        normals = _read(mesh.vertex_normals, 'vector', len(mesh.vertices), 3).astype(np.float64)
    else:
        corners = _read(mesh.attributes['.corner_vert'].data, 'value', len(mesh.loops), 1, np.int32)
        positions = positions[corners]
        normals = _read(mesh.corner_normals, 'vector', len(mesh.loops), 3).astype(np.float64)
    faces = normals
    if domain != 'POINT' and len(mesh.polygons):
        sizes = _read(mesh.polygons, 'loop_total', len(mesh.polygons), 1, np.int32)
        faces = np.repeat(_read(mesh.polygons, 'normal', len(mesh.polygons), 3).astype(np.float64), sizes, axis=0)
        # A face within 5 degrees of its corner's normal counts as it (docs/accuracy.md).
        faces = np.where((np.sum(faces * normals, axis=1) > math.cos(math.radians(5.0)))[:, None], normals, faces)
    linear = matrix[:3, :3]
    rotated = positions @ linear.T
    world = rotated + matrix[:3, 3]
    terms = np.abs(positions) @ np.abs(linear).T   # the products' sizes, before they cancel
    # The inverse transpose up to a positive factor: the cofactors times the determinant's sign.
    cofactors = np.array([np.cross(linear[:, (i + 1) % 3], linear[:, (i + 2) % 3]) for i in range(3)]).T
    with np.errstate(invalid='ignore'):   # Blender's own matrix may hold NaN: the test looks for it
        cofactors *= np.sign(np.linalg.det(linear)) or 1.0
    normals, faces = (_unit_rows(rows @ cofactors.T) for rows in (normals, faces))
    elements = world, normals, np.linalg.norm(terms, axis=1), matrix[:3, 3]
    return (*elements, faces) if with_faces else elements


def _unit_rows(rows):
    length = np.linalg.norm(rows, axis=1)
    return np.divide(rows, length[:, None], out=np.zeros_like(rows), where=length[:, None] > 0)


def light_power(light):
    """Colour times power, with exposure and temperature where Blender has them (Normalize on)."""
    data = light.data
    rgb = np.array(data.color, np.float64) * data.energy * 2.0 ** getattr(data, 'exposure', 0.0)
    if getattr(data, 'use_temperature', False):
        rgb = rgb * np.array(data.temperature_color, np.float64)
    return rgb


def _smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def is_soft(light):
    data = light.data
    if data.type == 'SUN':
        return data.angle > 0.0
    if data.type == 'AREA':
        return data.size > 0.0 and (data.size_y > 0.0 or data.shape in ('SQUARE', 'DISK'))
    return data.shadow_soft_size > 0.0


# Quadrature: Gauss-Legendre in one direction, uniform around (a periodic integrand).
_LEGENDRE = np.polynomial.legendre.leggauss(32)
_AROUND = 96


def _legendre(low, high):
    """Nodes and weights of the 32-point Gauss-Legendre rule on [low, high], (E, 32) each."""
    nodes, weights = _LEGENDRE
    half = (np.asarray(high) - np.asarray(low))[..., None] / 2.0
    return np.asarray(low)[..., None] + half * (nodes + 1.0), half * weights


def _basis(axis):
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    first = np.cross(axis, helper)
    first /= np.linalg.norm(first, axis=1)[:, None]
    return first, np.cross(axis, first)


def cone_quadrature(normals, axis, cos_half, attenuation=None):
    """The integral over a cone of directions (per element axis and half-angle cosine) of
    max(cos, 0) times ``attenuation(directions)``, by quadrature; (E,)."""
    cos_a, weight = _legendre(np.asarray(cos_half) * np.ones(len(normals)), np.ones(len(normals)))
    phi = (np.arange(_AROUND) + 0.5) * (2.0 * math.pi / _AROUND)
    first, second = _basis(axis)
    sin_a = np.sqrt(np.maximum(1.0 - cos_a ** 2, 0.0))
    directions = (cos_a[..., None, None] * axis[:, None, None, :]
                  + (sin_a[..., None] * np.cos(phi))[..., None] * first[:, None, None, :]
                  + (sin_a[..., None] * np.sin(phi))[..., None] * second[:, None, None, :])
    integrand = np.maximum(np.einsum('ek,eabk->eab', normals, directions), 0.0)
    if attenuation is not None:
        integrand = integrand * attenuation(directions)
    return (integrand.sum(axis=2) * weight).sum(axis=1) * (2.0 * math.pi / _AROUND)


def _spot_mask(light, towards):
    """Cycles' spot cone for directions ``towards`` (..., 3) from the element to the light."""
    data = light.data
    axes = np.array(light.matrix_world, np.float64)[:3, :3]
    frame = (axes / np.sum(axes * axes, axis=0)).T
    frame[2] *= -1.0
    local = -towards @ frame.T
    cos_cone = local[..., 2] / np.maximum(np.linalg.norm(local, axis=-1), 1e-300)
    cos_half = math.cos(data.spot_size / 2.0)
    width = (1.0 - cos_half) * data.spot_blend
    return _smoothstep((cos_cone - cos_half) * (1.0 / width if width > 0 else 1e30))


QUADRATURE = 2e-3   # the relative error of the quadratures below, where they are fine enough


def soft_value(light, positions, normals):
    """A soft light's bake value (E,) without rgb, by quadrature over its shape, and the
    quadrature's relative error per element (QUADRATURE, or more where it is too coarse)."""
    data = light.data
    matrix = np.array(light.matrix_world, np.float64)
    if data.type == 'SUN':
        half = data.angle / 2.0
        axis = np.broadcast_to(matrix[:3, 2] / np.linalg.norm(matrix[:3, 2]), positions.shape)
        value = cone_quadrature(normals, np.ascontiguousarray(axis), math.cos(half)) / (math.pi * math.sin(half)) ** 2
        return value, np.full(len(value), QUADRATURE)
    if data.type == 'AREA':
        return _area_value(data, matrix, positions, normals)
    r = data.shadow_soft_size
    towards = matrix[:3, 3] - positions
    distance = np.linalg.norm(towards, axis=1)
    axis = towards / distance[:, None]
    soft_falloff = getattr(data, 'use_soft_falloff', True)
    sin2 = r * r / (r * r + distance ** 2) if soft_falloff else np.minimum(r * r / distance ** 2, 1.0)
    mask = (lambda directions: _spot_mask(light, directions)) if data.type == 'SPOT' else None
    integral = cone_quadrature(normals, axis, np.sqrt(1.0 - sin2), mask)
    integral = np.where(sin2 >= 1.0, math.pi, integral)   # inside a sphere: its full radiance
    return integral / (4.0 * math.pi ** 3 * r * r), np.full(len(integral), QUADRATURE)


def _area_value(data, matrix, positions, normals):
    """Lambert's cosine law over the light's surface, by quadrature; its -Z side emits."""
    size_y = data.size_y if data.shape in ('RECTANGLE', 'ELLIPSE') else data.size
    u_axis, v_axis = matrix[:3, 0] * data.size, matrix[:3, 1] * size_y
    emission = -matrix[:3, 2] / np.linalg.norm(matrix[:3, 2])
    height = np.abs((positions - matrix[:3, 3]) @ emission)
    if data.shape in ('DISK', 'ELLIPSE'):
        radius, radial_weight = _legendre(0.0, 1.0)
        angle = (np.arange(_AROUND) + 0.5) * (2.0 * math.pi / _AROUND)
        x = (0.5 * radius[:, None] * np.cos(angle)).ravel()
        y = (0.5 * radius[:, None] * np.sin(angle)).ravel()
        cell = ((radial_weight * radius)[:, None] * np.full(_AROUND, 2.0 * math.pi / _AROUND) * 0.25).ravel()
        area = math.pi / 4.0
        spacing = max(np.linalg.norm(u_axis), np.linalg.norm(v_axis)) * math.pi / _AROUND
    else:
        grid = (np.arange(64) + 0.5) / 64.0 - 0.5
        x, y = (value.ravel() for value in np.meshgrid(grid, grid))
        cell, area = np.full(x.size, 1.0 / x.size), 1.0
        spacing = max(np.linalg.norm(u_axis), np.linalg.norm(v_axis)) / 64.0
    scale = np.linalg.norm(np.cross(u_axis, v_axis))
    points = matrix[:3, 3] + x[:, None] * u_axis + y[:, None] * v_axis          # (Q, 3)
    towards = points[None] - positions[:, None]                                 # (E, Q, 3)
    distance = np.linalg.norm(towards, axis=2)
    unit = towards / distance[..., None]
    cos_r = np.maximum(np.einsum('ek,eqk->eq', normals, unit), 0.0)
    cos_e = np.maximum(-np.einsum('k,eqk->eq', emission, unit), 0.0)
    spread_half = data.spread / 2.0
    attenuation = 1.0
    if spread_half < math.pi / 2 - 1e-6:
        tangent = np.sqrt(np.maximum(1.0 - cos_e ** 2, 0.0)) / np.maximum(cos_e, 1e-30)
        norm = 3.0 / spread_half ** 3 if spread_half <= 0.05 else 1.0 / (math.tan(spread_half) - spread_half)
        attenuation = np.maximum(math.tan(spread_half) - tangent, 0.0) * norm
    integral = (cos_r * cos_e * attenuation / distance ** 2 * cell * scale).sum(axis=1)
    # The midpoint rule's error grows as (spacing / height)^2 near the light's plane; closer
    # than half a cell, it says nothing (the element is not checked).
    with np.errstate(divide='ignore'):
        ratio = spacing / height
    coarse = np.where(ratio > 0.5, 1e6, 32.0 * ratio ** 2)
    return integral / (math.pi ** 2 * area * scale), QUADRATURE + coarse


def spread_value(light, positions, normals, radii=200, angles=400):
    """An area light with a spread, float64, by a fine polar midpoint rule about each
    element's foot point over the disk its spread lights (E,), in the bake's units: the
    attenuated Lambert integral times the light's power over pi^2 A."""
    data = light.data
    matrix = np.array(light.matrix_world, np.float64)
    size_y = data.size_y if data.shape in ('RECTANGLE', 'ELLIPSE') else data.size
    u_axis, v_axis = matrix[:3, 0] * data.size, matrix[:3, 1] * size_y
    lengths = np.array([np.linalg.norm(u_axis), np.linalg.norm(v_axis)])
    units = np.stack([u_axis / lengths[0], v_axis / lengths[1]])
    emission = -matrix[:3, 2] / np.linalg.norm(matrix[:3, 2])
    half = data.spread / 2.0
    tangent = math.tan(half)
    norm = 3.0 / half ** 3 if half <= 0.05 else 1.0 / (tangent - half)
    radius = (np.arange(radii) + 0.5) / radii
    angle = (np.arange(angles) + 0.5) * (2.0 * math.pi / angles)
    rr, aa = (grid.ravel() for grid in np.meshgrid(radius, angle))
    values = np.zeros(len(positions))
    for index, (point, normal) in enumerate(zip(positions, normals)):
        height = (point - matrix[:3, 3]) @ emission
        if height <= 0.0:
            continue
        reach = rr * height * tangent
        local = units @ (point - matrix[:3, 3]) + reach[:, None] * np.stack([np.cos(aa), np.sin(aa)], axis=1)
        scaled = local / lengths
        inside = (4.0 * (scaled ** 2).sum(axis=1) <= 1.0) if data.shape in ('DISK', 'ELLIPSE') else \
            (np.abs(scaled) <= 0.5).all(axis=1)
        towards = reach[:, None] * (np.cos(aa)[:, None] * units[0] + np.sin(aa)[:, None] * units[1]) - height * emission
        squared = reach ** 2 + height ** 2
        cos_r = np.maximum(towards @ normal, 0.0)
        attenuation = norm * np.maximum(tangent - reach / height, 0.0)
        cell = (height * tangent / radii) * (2.0 * math.pi / angles)
        values[index] = (cos_r * height * attenuation * reach * inside / squared ** 2).sum() * cell
    area = lengths.prod() * (math.pi / 4.0 if data.shape in ('DISK', 'ELLIPSE') else 1.0)
    return values * light_power(light)[0] / (math.pi ** 2 * area)


def light_terms(light, positions, normals):
    """Per element: the light's value rgb (E, 3); the value with cos = 1 and no mask, the scale
    of an absolute error; the distance to the light (inf for a sun); and the steepness of a
    spot's cone edge (None for other lights; 0 for a soft light, whose value the oracle
    integrates to about 1e-4)."""
    data = light.data
    matrix = np.array(light.matrix_world, np.float64)
    rgb = light_power(light)
    if is_soft(light):
        value, allowance = soft_value(light, positions, normals)
        if data.type == 'SUN':
            distance, point_like = np.full(len(positions), np.inf), np.full(len(positions), 1.0 / math.pi)
        else:
            distance = np.linalg.norm(matrix[:3, 3] - positions, axis=1)
            constant = 1.0 / math.pi ** 2 if data.type == 'AREA' else 1.0 / (4.0 * math.pi ** 2)
            with np.errstate(divide='ignore'):
                point_like = constant / distance ** 2   # the size of the value of a point at the centre
        return value[:, None] * rgb, np.stack([allowance * np.abs(value), point_like], axis=1)[:, :, None] * \
            np.abs(rgb), distance, 0.0
    if data.type == 'SUN':
        direction = matrix[:3, 2] / np.linalg.norm(matrix[:3, 2])
        cos = np.maximum(normals @ direction, 0.0)
        scale = np.full(len(positions), 1.0 / math.pi)
        return cos[:, None] * scale[:, None] * rgb, scale[:, None] * np.abs(rgb), np.full(len(positions), np.inf), None
    r = matrix[:3, 3] - positions
    distance = np.linalg.norm(r, axis=1)
    unit = np.divide(r, distance[:, None], out=np.zeros_like(r), where=distance[:, None] > 0)
    cos = np.maximum(np.sum(normals * unit, axis=1), 0.0)
    constant = 1.0 / math.pi ** 2 if data.type == 'AREA' else 1.0 / (4.0 * math.pi ** 2)
    with np.errstate(divide='ignore', over='ignore'):
        scale = np.where(distance > 0, constant / distance ** 2, 0.0)
    mask, steepness = np.ones(len(positions)), None
    if data.type == 'AREA':
        axis = matrix[:3, 2] / np.linalg.norm(matrix[:3, 2])
        mask = np.maximum(unit @ axis, 0.0)
    elif data.type == 'SPOT':
        axes = matrix[:3, :3]
        frame = (axes / np.sum(axes * axes, axis=0)).T
        frame[2] *= -1.0
        local = -unit @ frame.T
        cos_cone = local[:, 2] / np.maximum(np.linalg.norm(local, axis=1), 1e-300)
        cos_half = math.cos(data.spot_size / 2.0)
        width = (1.0 - cos_half) * data.spot_blend
        steepness = 1.0 / width if width > 0 else 1e30
        mask = _smoothstep((cos_cone - cos_half) * steepness)
    value = (cos * mask * scale)[:, None] * rgb
    return value, scale[:, None] * np.abs(rgb), distance, steepness


def light_direction(light, positions):
    """Directions (E, 3), not unit, from each position towards a hard light."""
    matrix = np.array(light.matrix_world, np.float64)
    return matrix[:3, 2][None, :] if light.data.type == 'SUN' else matrix[:3, 3] - positions


def frame_origin(objects, domain='POINT'):
    """The documented origin of the bake's float32 coordinates: the world's, or the baked
    meshes' centre when they lie more than 4096 of their sizes from it."""
    boxes = [world_elements(obj, domain)[0] for obj in objects]
    low = np.min([box.min(axis=0) for box in boxes], axis=0)
    high = np.max([box.max(axis=0) for box in boxes], axis=0)
    centre, extent = (low + high) / 2.0, float(np.max(high - low))
    return centre if np.max(np.abs(centre)) > 4096.0 * extent else np.zeros(3)


def bake_oracle(obj, lights, domain='POINT', intensity=1.0, ambient=(0.0, 0.0, 0.0), baked=None):
    """The oracle's bake of ``obj`` (baked together with ``baked``, default itself), an
    element-wise bound on the honest error of a float32 bake, and the sum of the lights'
    magnitudes (a method's relative error applies to each light, whatever its sign).  A
    vertex's values are the mean of its face corners' (a vertex without any: its own), as
    Cycles bakes a vertex."""
    if domain == 'POINT' and len(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.polygons):
        corners = bake_oracle(obj, lights, 'CORNER', intensity, ambient, baked)
        own = bake_oracle_elements(obj, lights, 'POINT', intensity, ambient, baked)
        return tuple(_vertex_means(obj, corner, vertex) for corner, vertex in zip(corners, own))
    return bake_oracle_elements(obj, lights, domain, intensity, ambient, baked)


def _vertex_means(obj, corner_values, vertex_values):
    """Each vertex's mean of its corners' values (N, 3); its own where it has no corner."""
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    corners = _read(mesh.attributes['.corner_vert'].data, 'value', len(mesh.loops), 1, np.int32)
    counts = np.bincount(corners, minlength=len(mesh.vertices))
    sums = np.stack([np.bincount(corners, weights=corner_values[:, axis], minlength=len(mesh.vertices))
                     for axis in range(3)], axis=1)
    return np.where(counts[:, None] > 0, sums / np.maximum(counts, 1)[:, None], vertex_values)


def bake_oracle_elements(obj, lights, domain, intensity, ambient, baked):
    """``bake_oracle`` of each element by its own normal (a vertex: by the vertex's normal)."""
    positions, normals, terms, translation, faces = world_elements(obj, domain, with_faces=True)
    origin = frame_origin(baked or [obj], domain)
    # float32 roundings of the position: of its products, its translation from the origin.
    position_error = 4.0 * EPS32 * (terms + np.linalg.norm(translation - origin) + np.linalg.norm(positions - origin, axis=1))
    value = np.zeros((len(positions), 3))
    slack = np.zeros((len(positions), 3))
    magnitude = np.zeros((len(positions), 3))
    for light in lights:
        term, unmasked, distance, steepness = light_terms(light, positions, normals)
        if not is_soft(light):   # no hard light from below an element's face (a smooth corner's), as in Cycles
            term = term * (np.sum(faces * light_direction(light, positions), axis=1) > 0.0)[:, None]
        value += term
        magnitude += np.abs(term)
        light_error = 2.0 * EPS32 * np.linalg.norm(np.array(light.matrix_world.translation) - origin) \
            if light.data.type != 'SUN' else 0.0
        with np.errstate(divide='ignore', invalid='ignore'):
            relative = 16.0 * EPS32 + 3.0 * (position_error + light_error) / distance
        relative = np.where(np.isfinite(relative), relative, 1.0)
        if steepness == 0.0:      # a soft light: its quadrature's error, and float32's as for a point
            slack += unmasked[:, 0] + np.minimum(relative, 1.0)[:, None] * unmasked[:, 1]
            continue
        if steepness is not None:
            relative = relative + np.minimum(1.5 * steepness * relative, 1.0)
        slack += np.minimum(relative, 1.0)[:, None] * unmasked
    return intensity * value + np.asarray(ambient), intensity * slack, intensity * magnitude
