# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake All and baking in Vertex Paint mode, checked against the analytic point light (the
menu entries are drawn in test_panels)."""

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, analytic_point, cycles_vertices, read_colors, select_only
from test_conventions import refused

LIGHT, POWER = (0.0, 0.0, 5.0), 500.0


def assert_lit(obj, expected=None):
    if expected is None:
        expected = cycles_vertices(obj, lambda positions, normals, faces: analytic_point(positions, normals, LIGHT, POWER,
                                                                                         faces=faces))
    np.testing.assert_allclose(read_colors(obj.data, "LambertBake")[:, :3], expected, rtol=3e-5, atol=1e-7)


def test_bake_all_bakes_every_mesh_of_the_view_layer_selected_or_hidden_or_not(scene):
    spheres = [add_sphere(f"Sphere {index}", location=(3.0 * index, 0.0, 0.0)) for index in range(3)]
    add_light('POINT', location=LIGHT, energy=POWER)
    spheres[1].hide_set(True)
    select_only(spheres[0])
    assert bpy.ops.lambert_bake.bake_all() == {'FINISHED'}
    for sphere in spheres:
        assert_lit(sphere)


def test_bake_works_in_vertex_paint_mode_and_is_refused_in_edit_mode(scene):
    sphere = add_sphere()
    add_light('POINT', location=LIGHT, energy=POWER)
    select_only(sphere)
    bpy.ops.object.mode_set(mode='VERTEX_PAINT')
    try:
        assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    # As a render: the paint mode's own vertex normals (up to a third of a degree apart here) are not used.
    assert_lit(sphere)
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        refused(bpy.ops.lambert_bake.bake, "Switch to Object or Vertex Paint Mode to bake")
        refused(bpy.ops.lambert_bake.bake_all, "Switch to Object or Vertex Paint Mode to bake")
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')



def test_bake_all_with_no_mesh_says_there_is_none_in_the_view_layer(scene):
    add_light('POINT', location=LIGHT, energy=POWER)
    with pytest.raises(RuntimeError, match="No meshes to bake in the view layer 'ViewLayer'"):
        bpy.ops.lambert_bake.bake_all()
