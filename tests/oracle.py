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


def world_elements(obj, domain='POINT'):
    """World positions (E, 3) and unit normals of the evaluated mesh's elements, float64, and
    each position's float32 rounding scale: the sizes of the terms that make it (|M co| and
    the translation), relative to a world origin at 0."""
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
    linear = matrix[:3, :3]
    rotated = positions @ linear.T
    world = rotated + matrix[:3, 3]
    terms = np.abs(positions) @ np.abs(linear).T   # the products' sizes, before they cancel
    # The inverse transpose up to a positive factor: the cofactors times the determinant's sign.
    cofactors = np.array([np.cross(linear[:, (i + 1) % 3], linear[:, (i + 2) % 3]) for i in range(3)]).T
    with np.errstate(invalid='ignore'):   # Blender's own matrix may hold NaN: the test looks for it
        cofactors *= np.sign(np.linalg.det(linear)) or 1.0
    normals = normals @ cofactors.T
    length = np.linalg.norm(normals, axis=1)
    normals = np.divide(normals, length[:, None], out=np.zeros_like(normals), where=length[:, None] > 0)
    return world, normals, np.linalg.norm(terms, axis=1), matrix[:3, 3]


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


def light_terms(light, positions, normals):
    """Per element: the light's value rgb (E, 3); the value with cos = 1 and no mask, the scale
    of an absolute error; the distance to the light (inf for a sun); and the steepness of a
    spot's cone edge (None for other lights)."""
    data = light.data
    matrix = np.array(light.matrix_world, np.float64)
    rgb = light_power(light)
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
    magnitudes (a method's relative error applies to each light, whatever its sign)."""
    positions, normals, terms, translation = world_elements(obj, domain)
    origin = frame_origin(baked or [obj], domain)
    # float32 roundings of the position: of its products, its translation from the origin.
    position_error = 4.0 * EPS32 * (terms + np.linalg.norm(translation - origin) + np.linalg.norm(positions - origin, axis=1))
    value = np.zeros((len(positions), 3))
    slack = np.zeros((len(positions), 3))
    magnitude = np.zeros((len(positions), 3))
    for light in lights:
        term, unmasked, distance, steepness = light_terms(light, positions, normals)
        value += term
        magnitude += np.abs(term)
        light_error = 2.0 * EPS32 * np.linalg.norm(np.array(light.matrix_world.translation) - origin) \
            if light.data.type != 'SUN' else 0.0
        with np.errstate(divide='ignore', invalid='ignore'):
            relative = 16.0 * EPS32 + 3.0 * (position_error + light_error) / distance
        relative = np.where(np.isfinite(relative), relative, 1.0)
        if steepness is not None:
            relative = relative + np.minimum(1.5 * steepness * relative, 1.0)
        slack += np.minimum(relative, 1.0)[:, None] * unmasked
    return intensity * value + np.asarray(ambient), intensity * slack, intensity * magnitude
