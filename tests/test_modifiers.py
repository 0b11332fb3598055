# SPDX-License-Identifier: GPL-3.0-or-later
"""Meshes whose modifiers change their topology: baked as they are before their modifiers
(against the analytic light at the mesh's own vertices), with a warning naming them, or
refused; their evaluated mesh still casts shadows (against Cycles)."""

import bpy
from mathutils import Matrix
import numpy as np
import pytest

from helpers import add_light, analytic_point, cycles_bake, read_colors, select_only
from test_shadows import agreement

LIGHT, POWER = (0.4, -0.3, 3.0), 300.0


def base_vertices(obj):
    """World positions and unit normals of the mesh before its modifiers, float64."""
    mesh, matrix = obj.data, obj.matrix_world
    normal_matrix = matrix.to_3x3().inverted_safe().transposed()
    positions = np.array([tuple(matrix @ vertex.co) for vertex in mesh.vertices])
    normals = np.array([tuple((normal_matrix @ vertex.normal).normalized()) for vertex in mesh.vertices])
    return positions, normals


@pytest.fixture
def mirrored(scene):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=12, y_subdivisions=8, size=1.0, location=(0.2, 0.1, 0.0),
                                    rotation=(0.2, 0.0, 0.3))
    obj = bpy.context.active_object
    obj.modifiers.new("Mirror", 'MIRROR')
    obj.modifiers.new("Copies", 'ARRAY').count = 3
    obj.modifiers.new("Smooth", 'SUBSURF').levels = 1
    add_light('POINT', location=LIGHT, energy=POWER)
    select_only(obj)
    return obj


def test_a_mesh_with_mirror_array_and_subdivision_is_baked_before_them_with_a_warning(mirrored, capfd):
    assert len(mirrored.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.vertices) > len(mirrored.data.vertices)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    positions, normals = base_vertices(mirrored)
    np.testing.assert_allclose(read_colors(mirrored.data, "LambertBake")[:, :3],
                               analytic_point(positions, normals, LIGHT, POWER), rtol=3e-5, atol=1e-7)
    out = capfd.readouterr().out
    assert "Mirror (Mirror), Copies (Array), Smooth (Subsurf) change the topology" in out


def test_refuse_keeps_the_error_and_writes_nothing(mirrored):
    with pytest.raises(RuntimeError, match="its modifiers change the topology .*Mirror \\(Mirror\\)"):
        bpy.ops.lambert_bake.bake(topology_modifiers='REFUSE')
    assert "LambertBake" not in mirrored.data.attributes


def test_the_evaluated_mesh_casts_shadows_where_only_the_modifier_puts_it(scene):
    scene.lambert_bake.shadows = True
    scene.world = None
    scene.render.engine, scene.cycles.device = 'CYCLES', 'CPU'
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=40, y_subdivisions=40, size=6.0)
    floor = bpy.context.active_object
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 1.2))
    block = bpy.context.active_object
    block.data.transform(Matrix.Translation((1.5, 0.0, 0.0)))
    block.modifiers.new("Mirror", 'MIRROR')   # a second block at x = -1.5, only in the evaluated mesh
    light = add_light('POINT', location=(0.0, 0.0, 4.0), energy=POWER)
    select_only(floor, block)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    got = read_colors(floor.data, "LambertBake")[:, 0].astype(np.float64)
    positions = np.array([tuple(vertex.co) for vertex in floor.data.vertices])
    under_mirrored = (np.abs(positions[:, 0] + 1.9) < 0.2) & (np.abs(positions[:, 1]) < 0.2)
    assert under_mirrored.any() and np.all(got[under_mirrored] == 0.0)
    expected = cycles_bake(floor, [light], 1)[:, 0]
    select_only(floor)
    assert bpy.ops.lambert_bake.bake(shadows=False, attribute_name="Unshadowed") == {'FINISHED'}
    share, error = agreement(got, expected, read_colors(floor.data, "Unshadowed")[:, 0].astype(np.float64))
    assert share >= 0.99 and error <= 0.02, (share, error)
