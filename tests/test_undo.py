# SPDX-License-Identifier: GPL-3.0-or-later
"""Undo and redo of a bake, as the UI does them (the operator pushes an undo step)."""

import bpy
import numpy as np

from helpers import add_light, add_sphere, read_colors, select_only


def bake_with_undo(**options):
    # The second argument asks for an undo push, as a button press or menu entry does.
    return bpy.ops.lambert_bake.bake('EXEC_DEFAULT', True, **options)


def test_undo_removes_the_bake_and_redo_restores_it(scene):
    sphere = add_sphere()
    add_light('POINT', location=(2.0, 1.0, 3.0), energy=200.0)
    select_only(sphere)
    bpy.ops.ed.undo_push(message="Scene ready")
    assert bake_with_undo() == {'FINISHED'}
    baked = read_colors(bpy.data.objects["Sphere"].data, "LambertBake")

    bpy.ops.ed.undo()
    assert "LambertBake" not in bpy.data.objects["Sphere"].data.attributes

    bpy.ops.ed.redo()
    np.testing.assert_array_equal(read_colors(bpy.data.objects["Sphere"].data, "LambertBake"), baked)


def test_undo_restores_the_previous_bake(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(2.0, 1.0, 3.0), energy=200.0)
    select_only(sphere)
    bpy.ops.ed.undo_push(message="Scene ready")
    bake_with_undo()
    first = read_colors(sphere.data, "LambertBake")
    light.data.energy = 50.0
    bpy.ops.ed.undo_push(message="Dimmer light")
    bake_with_undo(method='INTEGRATED', table_size=21)
    assert not np.array_equal(read_colors(bpy.data.objects["Sphere"].data, "LambertBake"), first)
    bpy.ops.ed.undo()
    bpy.ops.ed.undo()
    np.testing.assert_array_equal(read_colors(bpy.data.objects["Sphere"].data, "LambertBake"), first)
