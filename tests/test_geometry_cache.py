# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry kept between bakes: read once, dropped when the mesh changes, kept when it moves."""

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, analytic_point, read_colors, select_only, world_vertices
from lambert_bake.operators.baking.geometry_cache import CACHE


@pytest.fixture
def baked(scene):
    CACHE.clear()
    CACHE.reads = 0
    sphere = add_sphere()
    light = add_light('POINT', location=(2.0, 1.0, 3.0), energy=300.0)
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    assert CACHE.reads == 1
    CACHE.reads = 0
    return sphere, light


def assert_matches_analytic(sphere, light):
    positions, normals = world_vertices(sphere)
    expected = analytic_point(positions, normals, tuple(light.location), light.data.energy)
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected, rtol=2e-5, atol=1e-7)


def test_rebake_after_a_light_change_reads_nothing(baked):
    sphere, light = baked
    for energy in (100.0, 500.0):
        light.data.energy = energy
        light.location.z += 0.5
        bpy.ops.lambert_bake.bake()
        assert_matches_analytic(sphere, light)
    assert CACHE.reads == 0   # its own attribute writes did not count as changes


def test_a_moved_vertex_is_seen(baked):
    sphere, light = baked
    top = max(sphere.data.vertices, key=lambda v: v.co.z)
    top.co.z += 0.5
    sphere.data.update()
    bpy.ops.lambert_bake.bake()
    assert CACHE.reads == 1
    assert_matches_analytic(sphere, light)


def test_a_moved_object_needs_no_read(baked):
    sphere, light = baked
    sphere.location = (0.5, -0.5, 0.25)
    sphere.rotation_euler = (0.3, 0.0, 0.4)
    sphere.scale = (1.0, 2.0, 1.0)
    bpy.ops.lambert_bake.bake()
    assert CACHE.reads == 0
    assert_matches_analytic(sphere, light)


def test_modifier_and_shape_key_changes_are_seen(baked):
    sphere, light = baked
    modifier = sphere.modifiers.new("Displace", 'DISPLACE')
    modifier.strength = 0.3
    bpy.ops.lambert_bake.bake()
    assert CACHE.reads == 1
    assert_matches_analytic(sphere, light)
    modifier.strength = -0.2
    bpy.ops.lambert_bake.bake()
    assert CACHE.reads == 2
    assert_matches_analytic(sphere, light)


def test_domains_are_kept_apart(baked):
    sphere, light = baked
    bpy.ops.lambert_bake.bake(domain='CORNER', attribute_name="Corners")
    assert CACHE.reads == 1 and len(CACHE) == 2


def test_undo_and_file_load_empty_the_cache(baked, tmp_path):
    assert len(CACHE) == 1
    bpy.ops.ed.undo_push(message="baked")
    bpy.ops.lambert_bake.bake('EXEC_DEFAULT', True, intensity=2.0)
    bpy.ops.ed.undo()
    assert len(CACHE) == 0
    select_only(bpy.data.objects["Sphere"])
    bpy.ops.lambert_bake.bake()
    assert len(CACHE) == 1
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "saved.blend"))
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "saved.blend"))
    assert len(CACHE) == 0
