# SPDX-License-Identifier: GPL-3.0-or-later
"""Extreme but finite scenes: the right value, within float32's precision of the float64
oracle, or a refusal that names the object or light; never NaN, infinity or a silent black."""

import math

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, read_colors, select_only
from oracle import FLOAT32_TINY, bake_oracle, method_bound

METHODS = [('REFERENCE', 2001, 'TRUNCATE'), ('SQRT_TABLE', 201, 'NEAREST'), ('INTEGRATED', 2001, 'TRUNCATE'),
           ('INTEGRATED', 21, 'NEAREST'), ('FAST_RSQRT', 2001, 'TRUNCATE')]


def assert_matches_oracle(obj, lights, method, size, rounding, domain, name="LambertBake", baked=None):
    expected, slack, magnitude = bake_oracle(obj, lights, domain, baked=baked)
    got = read_colors(obj.data, name)[:, :3].astype(np.float64)
    assert np.all(np.isfinite(got))
    bound = slack + method_bound(method, size, rounding) * 1.01 * magnitude + 4 * FLOAT32_TINY
    excess = np.abs(got - expected) - bound
    assert excess.max() <= 0.0, (method, domain, float(excess.max()), float(np.abs(expected).max()))
    lit = expected > 1e3 * bound
    assert np.all(got[lit] > 0.0)       # never a silent black


def bake(method, size, rounding, domain, **options):
    return bpy.ops.lambert_bake.bake(method=method, table_size=size, rounding=rounding, domain=domain,
                                     attribute_name="LambertBake" if domain == 'POINT' else "Corners", **options)


@pytest.mark.parametrize('scale', [1e-30, 1e-12, 1.0, 1e12, 1e23])
@pytest.mark.parametrize('offset', [0.0, 1e6])
def test_a_scene_of_any_size_anywhere(scene, scale, offset):
    """A sphere of radius ``scale``, ``offset`` radii from the origin, lit by a point, a spot,
    an area light and a sun placed at a few radii; up to 1e29 from the origin."""
    centre = np.array([offset * scale, -0.5 * offset * scale, 0.25 * offset * scale])
    sphere = add_sphere(segments=24, rings=12)
    sphere.scale = (scale, scale, scale)
    sphere.location = tuple(centre)
    power = min(100.0 * scale * scale, 1e30)
    lights = [add_light('POINT', location=tuple(centre + (2.0 * scale, -1.0 * scale, 1.5 * scale)), energy=power),
              add_light('SPOT', location=tuple(centre + (0.0, 0.0, 3.0 * scale)), target=tuple(centre),
                        energy=power, spot_size=0.6, spot_blend=0.3),
              add_light('AREA', location=tuple(centre + (-2.0 * scale, 0.0, 1.0 * scale)), target=tuple(centre),
                        energy=power, size=0.01 * scale),
              add_light('SUN', target=(0.2, 0.1, -1.0), energy=2.0)]
    select_only(sphere)
    for method, size, rounding in METHODS:
        for domain in ('POINT', 'CORNER'):
            assert bake(method, size, rounding, domain) == {'FINISHED'}
            assert_matches_oracle(sphere, lights, method, size, rounding, domain,
                                  "LambertBake" if domain == 'POINT' else "Corners")


def grid_with_a_vertex_at_the_origin(name="Grid"):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=8, y_subdivisions=8, size=2.0)
    grid = bpy.context.active_object
    grid.name = name
    assert any(tuple(v.co) == (0.0, 0.0, 0.0) for v in grid.data.vertices)
    return grid


@pytest.mark.parametrize('distance', [1e-3, 1e-7, 1e-12, 1e-18])
def test_a_light_very_close_to_a_vertex(scene, distance):
    """A vertex on the world's origin, a light straight above it: float32 resolves the distance."""
    grid = grid_with_a_vertex_at_the_origin()
    light = add_light('POINT', location=(0.0, 0.0, distance), energy=1e-3)
    select_only(grid)
    centre = next(v.index for v in grid.data.vertices if tuple(v.co) == (0.0, 0.0, 0.0))
    for method, size, rounding in reversed(METHODS):    # REFERENCE last
        bake(method, size, rounding, 'POINT')
        assert_matches_oracle(grid, [light], method, size, rounding, 'POINT')
    value = read_colors(grid.data, "LambertBake")[centre, 0]
    assert value == pytest.approx(light.data.energy / (4 * math.pi ** 2 * light.location.z ** 2), rel=1e-5)


def test_a_light_closer_than_float32_can_measure_is_refused_by_name(scene):
    grid = grid_with_a_vertex_at_the_origin()
    add_light('POINT', "Touching", location=(0.0, 0.0, 1e-30), energy=1e-3)
    select_only(grid)
    with pytest.raises(RuntimeError, match="Object 'Grid': Light 'Touching': it is closer to a vertex than float32 "
                                           "can measure"):
        bpy.ops.lambert_bake.bake()


def test_a_light_on_a_vertex_gives_zero_there(scene):
    grid = grid_with_a_vertex_at_the_origin()
    add_light('POINT', location=(0.0, 0.0, 0.0), energy=1e3)
    select_only(grid)
    for method, size, rounding in METHODS:
        assert bake(method, size, rounding, 'POINT') == {'FINISHED'}
        colors = read_colors(grid.data, "LambertBake")
        assert np.all(np.isfinite(colors)) and not colors[:, :3].any()   # the rest is lit edge-on: cos 0


def test_the_typed_limit_is_accepted_and_beyond_it_refused(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(0.0, 0.0, 3.0), energy=1e30)   # stored as float32(1e30)
    select_only(sphere)
    assert light.data.energy > 1e30
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    assert_matches_oracle(sphere, [light], 'REFERENCE', 2001, 'TRUNCATE', 'POINT')
    light.data.energy = 1.01e30
    with pytest.raises(RuntimeError, match="Light 'Point': its colour and power is beyond 1e\\+30"):
        bpy.ops.lambert_bake.bake()


def test_a_value_beyond_float32_is_refused_naming_the_light_and_object(scene):
    sphere = add_sphere()
    other = add_sphere("Other", location=(5.0, 0.0, 0.0))
    top = max(sphere.data.vertices, key=lambda v: v.co.z)
    add_light('POINT', "Blinding", location=(0.0, 0.0, top.co.z + 1e-6), energy=1e30)
    select_only(other, sphere)
    bpy.ops.lambert_bake.bake(intensity=0.0)
    before = [read_colors(obj.data, "LambertBake") for obj in (sphere, other)]
    for method, size, rounding in METHODS:
        with pytest.raises(RuntimeError, match="Object 'Sphere': Light 'Blinding': its light here exceeds the "
                                               "largest float32 colour"):
            bake(method, size, rounding, 'POINT')
    for obj, colors in zip((sphere, other), before):
        np.testing.assert_array_equal(read_colors(obj.data, "LambertBake"), colors)   # nothing written


@pytest.mark.parametrize('scale,match', [(1e31, "vertices reach 1e\\+31 in world space, beyond 1e\\+30"),
                                         (float('inf'), "reach 3.4e\\+38"),   # Blender stores inf as FLT_MAX
                                         (float('nan'), "not finite")])
def test_an_object_beyond_float32_is_refused_by_name(scene, scale, match):
    sphere = add_sphere("Huge")
    sphere.scale = (scale, 1.0, 1.0)
    add_light('SUN')
    select_only(sphere)
    with pytest.raises(RuntimeError, match=f"Object 'Huge': .*{match}"):
        bpy.ops.lambert_bake.bake()


@pytest.mark.parametrize('far', [1e12, 1e25])
def test_a_far_light_and_a_near_one_together(scene, far):
    """A light far beyond the meshes shades like a sun; the near one keeps its own detail."""
    sphere = add_sphere(segments=24, rings=12)
    lights = [add_light('POINT', "Far", location=(far, 0.0, far), energy=1e30),
              add_light('SPOT', "FarSpot", location=(0.0, far, far), target=(0.0, 0.0, 0.0), energy=1e30,
                        spot_size=0.5),
              add_light('POINT', "Near", location=(0.0, 2.0, 0.5), energy=100.0)]
    select_only(sphere)
    for method, size, rounding in METHODS:
        bake(method, size, rounding, 'POINT')
        assert_matches_oracle(sphere, lights, method, size, rounding, 'POINT')


@pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'), reason="comparing needs OpenImageIO")
def test_a_comparison_refuses_what_float32_cannot_hold_and_leaves_no_folder(scene, tmp_path):
    sphere = add_sphere()
    top = max(sphere.data.vertices, key=lambda v: v.co.z)
    add_light('POINT', "Blinding", location=(0.0, 0.0, top.co.z + 1e-6), energy=1e30)
    select_only(sphere)
    with pytest.raises(RuntimeError, match="Object 'Sphere': Light 'Blinding'"):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    assert list(tmp_path.iterdir()) == [] and not any(name.startswith("LambertBake") for name in
                                                      sphere.data.attributes.keys())
