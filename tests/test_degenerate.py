# SPDX-License-Identifier: GPL-3.0-or-later
"""Degenerate scenes bake as Cycles bakes them, or are refused with a message that names
what to fix, never a traceback: a mesh of loose vertices with shadows, an area light's spread
of 0, lights scaled to 0."""

import math

import bpy
import numpy as np
import pytest

from helpers import add_light, cycles_bake, cycles_stage, read_colors, select_only
from lambert_bake.engine import BakeError, BakeSettings, bake


@pytest.fixture
def floor(scene):
    cycles_stage(scene)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=4.0)
    floor = bpy.context.active_object
    select_only(floor)
    return floor


def ours(obj):
    select_only(obj)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    return read_colors(obj.data, "LambertBake")[:, :3].astype(np.float64)


def test_a_mesh_of_loose_vertices_bakes_with_shadows(floor):
    mesh = bpy.data.meshes.new("Dots")
    mesh.from_pydata([(0.0, 0.0, 1.0), (0.5, 0.0, 1.0), (0.0, 0.5, 1.0)], [], [])
    dots = bpy.data.objects.new("Dots", mesh)
    bpy.context.scene.collection.objects.link(dots)
    add_light('POINT', location=(0.0, 0.0, 3.0), energy=100.0)
    result = bake(bpy.context, BakeSettings(), [dots, floor])
    assert result.elements == 3 + len(floor.data.vertices)
    assert np.all(np.isfinite(read_colors(mesh, "LambertBake")))


def test_a_spread_of_zero_lights_straight_down_as_cycles(floor):
    light = add_light('AREA', location=(0.23, -0.13, 2.0), energy=100.0, size=1.0, spread=0.0)   # no edge on a vertex
    got, expected = ours(floor)[:, 0], cycles_bake(floor, [light], 16)[:, 0]
    lit = expected > 0.0
    assert 0.02 < lit.mean() < 0.2   # the light's footprint, and no more
    np.testing.assert_allclose(got[lit], expected[lit], rtol=1e-3)
    assert not got[~lit].any()


@pytest.mark.parametrize('kind,scale', [('SUN', (0.0, 0.0, 0.0)), ('SUN', (1.0, 1.0, 0.0)), ('SPOT', (1.0, 0.0, 1.0)),
                                        ('AREA', (0.0, 1.0, 1.0)), ('AREA', (1.0, 1.0, 0.0))])
def test_a_light_scaled_to_zero_gives_no_light_as_in_cycles_and_says_so(floor, kind, scale, capfd):
    key = add_light('POINT', "Key", location=(0.5, 0.5, 3.0), energy=200.0)
    flat = add_light(kind, "Flat", location=(0.0, 0.0, 2.0), target=(0.0, 0.0, 0.0), energy=100.0,
                     **{'SUN': {'angle': 0.1}, 'SPOT': {}, 'AREA': {'size': 1.0}}[kind])
    flat.scale = scale
    bpy.context.view_layer.update()
    expected = cycles_bake(floor, [key, flat], 1)   # each light alone (Cycles picks one a sample), summed
    key.hide_render = True
    assert not cycles_bake(floor, [flat], 4).any()   # Cycles gives it no light
    key.hide_render = False
    np.testing.assert_allclose(ours(floor), expected, rtol=1e-4, atol=1e-6)
    assert "Light 'Flat': its scale" in capfd.readouterr().out
    bpy.data.objects.remove(key)
    with pytest.raises(BakeError, match=r"No lights \(Light 'Flat': its scale .* gives no light"):
        bake(bpy.context, BakeSettings(), [floor])


def test_a_point_light_scaled_to_zero_lights_as_in_cycles(floor):
    light = add_light('POINT', location=(0.3, 0.2, 2.0), energy=100.0, shadow_soft_size=0.5)
    light.scale = (0.0, 0.0, 0.0)
    bpy.context.view_layer.update()
    got, expected = ours(floor), cycles_bake(floor, [light], 256)
    lit = expected[:, 0] > 0.05 * expected[:, 0].max()
    assert abs(np.median(got[lit, 0] / expected[lit, 0]) - 1.0) < 0.02
    assert math.isfinite(got.sum())
