# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry kept between bakes: read once, never served stale, kept when the object moves.

Every test edits the mesh in the way the cache once missed, then checks the bake against
the analytic value computed from the mesh as it now is (mathutils, float64).
"""

import bpy
import numpy as np
import pytest

from helpers import (add_light, add_sphere, analytic_point, cycles_vertices, live_session, read_colors, select_only,
                     world_vertices)
from lambert_bake.engine.bake import live
from lambert_bake.engine.scene.geometry_cache import CACHE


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


def assert_matches_analytic(sphere, light, domain='POINT', name="LambertBake"):
    def lit(positions, normals, faces):
        return analytic_point(positions, normals, tuple(light.location), light.data.energy, faces=faces)
    if domain == 'POINT':
        expected = cycles_vertices(sphere, lit)
    else:
        expected = lit(*world_vertices(sphere, domain, with_faces=True))
    np.testing.assert_allclose(read_colors(sphere.data, name)[:, :3], expected, rtol=2e-5, atol=1e-7)


def move_top_vertex(sphere, dz=0.5):
    top = max(sphere.data.vertices, key=lambda v: v.co.z)
    top.co.z += dz
    sphere.data.update()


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


def test_undo_keeps_only_what_is_still_there_and_file_load_empties_the_cache(baked, tmp_path):
    sphere, light = baked
    bpy.ops.ed.undo_push(message="baked")
    other = add_sphere("Other", location=(3.0, 0.0, 0.0))
    select_only(other)
    bpy.ops.lambert_bake.bake('EXEC_DEFAULT', True)
    assert len(CACHE) == 2
    bpy.ops.ed.undo()
    assert len(CACHE) == 1 and "Other" not in bpy.data.objects
    select_only(bpy.data.objects["Sphere"])
    bpy.ops.lambert_bake.bake()
    assert_matches_analytic(bpy.data.objects["Sphere"], bpy.data.objects["Point"])
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "saved.blend"))
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "saved.blend"))
    assert len(CACHE) == 0


# --- the sequences that once served stale geometry -------------------------------------

@pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'), reason="comparing needs OpenImageIO")
def test_compare_then_edit_then_bake(baked, tmp_path):
    from helpers import set_method_list
    sphere, light = baked
    set_method_list(bpy.context.scene, (('REFERENCE', 2001), ('INTEGRATED', 21)))
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(camera)
    camera.location, camera.rotation_euler = (0.0, -7.0, 1.0), (1.45, 0.0, 0.0)
    bpy.context.scene.camera = camera
    assert bpy.ops.lambert_bake.compare(directory=str(tmp_path)) == {'FINISHED'}
    for step in range(3):
        move_top_vertex(sphere, 0.3)
        bpy.ops.lambert_bake.bake()
        assert_matches_analytic(sphere, light)


def test_two_bakes_and_an_edit_between_two_evaluations(baked):
    """Scripted bakes: the second bake's write and the edit reach Blender's next evaluation together."""
    from lambert_bake.engine import BakeSettings, bake
    sphere, light = baked
    bake(bpy.context, BakeSettings(shadows=False))
    bake(bpy.context, BakeSettings(shadows=False))
    top = max(sphere.data.vertices, key=lambda v: v.co.z)
    top.co.z += 0.5
    bake(bpy.context, BakeSettings(shadows=False))
    assert_matches_analytic(sphere, light)


def test_live_relighting_then_edit(baked):
    from lambert_bake.engine.bake import live
    sphere, light = baked
    assert bpy.ops.lambert_bake.live_toggle() == {'FINISHED'}
    try:
        light.location.x += 0.5
        bpy.context.evaluated_depsgraph_get()
        live.run_pending()
        move_top_vertex(sphere)
        light.location.x -= 0.25
        bpy.context.evaluated_depsgraph_get()
        live.run_pending()
        assert_matches_analytic(sphere, light)
    finally:
        live.LIVE.stop()


def test_bake_undo_edit_bake(baked):
    sphere, light = baked
    light_name = light.name
    bpy.ops.ed.undo_push(message="baked")
    bpy.ops.lambert_bake.bake('EXEC_DEFAULT', True, intensity=1.0)
    bpy.ops.ed.undo()
    sphere = bpy.data.objects["Sphere"]
    move_top_vertex(sphere)
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    assert_matches_analytic(sphere, bpy.data.objects[light_name])


def test_flipped_faces_with_the_same_counts(baked):
    """Flipping every face keeps the positions and the counts; the vertex normals turn round."""
    sphere, light = baked
    sphere.data.flip_normals()
    sphere.data.update()
    bpy.ops.lambert_bake.bake()
    assert_matches_analytic(sphere, light)


@pytest.mark.parametrize('domain', ['CORNER', 'POINT'])
def test_sharp_edges_change_the_corner_normals(baked, domain):
    """Flat faces change the corners' normals, and so a vertex's light (its corners' mean)."""
    sphere, light = baked
    bpy.ops.lambert_bake.bake(domain=domain, attribute_name="Corners")
    sharp = sphere.data.attributes.new("sharp_face", 'BOOLEAN', 'FACE') if "sharp_face" not in sphere.data.attributes \
        else sphere.data.attributes["sharp_face"]
    sharp.data.foreach_set('value', np.ones(len(sphere.data.polygons), bool))
    sphere.data.update()
    bpy.ops.lambert_bake.bake(domain=domain, attribute_name="Corners")
    assert_matches_analytic(sphere, light, domain, "Corners")


def test_a_rebake_of_an_unchanged_mesh_does_not_even_check_it(baked):
    sphere, light = baked
    CACHE.checks = 0
    light.location.x += 0.5
    bpy.ops.lambert_bake.bake()
    assert CACHE.checks == 0 and CACHE.reads == 0
    assert_matches_analytic(sphere, light)


def test_an_animated_shape_key_is_seen_at_a_frame_change(baked):
    sphere, light = baked
    sphere.shape_key_add(name="Basis")
    key = sphere.shape_key_add(name="Up")
    for point in key.data:
        point.co.z += 1.0
    key.value = 0.0
    key.keyframe_insert("value", frame=1)
    key.value = 1.0
    key.keyframe_insert("value", frame=10)
    bpy.context.scene.frame_set(1)
    bpy.ops.lambert_bake.bake()
    bpy.context.scene.frame_set(10)
    bpy.ops.lambert_bake.bake()
    assert_matches_analytic(sphere, light)


def test_without_its_handler_the_cache_checks_every_mesh(baked, monkeypatch):
    from lambert_bake.engine.scene import changes
    sphere, light = baked
    bpy.app.handlers.depsgraph_update_post.remove(changes._on_depsgraph_update)
    try:
        move_top_vertex(sphere)
        bpy.context.evaluated_depsgraph_get()      # the update nobody told the cache of
        bpy.ops.lambert_bake.bake()
        assert_matches_analytic(sphere, light)
    finally:
        bpy.app.handlers.depsgraph_update_post.append(changes._on_depsgraph_update)


def test_a_live_rebake_sees_an_edit_that_its_own_evaluation_brings_in(baked):
    """An edit not evaluated before the timer's re-bake reaches the cache through the re-bake's
    own evaluation: live relighting looks away from its updates, the cache does not."""
    sphere, light = baked
    with live_session(sphere):
        light.location.x += 0.5
        bpy.context.evaluated_depsgraph_get()   # the light's move, seen
        move_top_vertex(sphere)                 # an edit nobody has evaluated yet
        live.run_pending()
        assert_matches_analytic(sphere, light)


def test_a_finely_divided_smooth_mesh_keeps_its_vertices_as_a_vertex_bakes_elements(scene):
    """Faces within 5 degrees of their corners' normals count as them: a fine smooth sphere's
    vertex bake shades its vertices (as many elements as vertices), a coarse one its corners."""
    fine, coarse = add_sphere("Fine", segments=128, rings=64), add_sphere("Coarse", location=(3.0, 0.0, 0.0))
    add_light('POINT', location=(2.0, 1.0, 3.0), energy=300.0)
    select_only(fine, coarse)
    bpy.ops.lambert_bake.bake()
    pieces = {obj.name: CACHE.piece(obj, obj.evaluated_get(bpy.context.evaluated_depsgraph_get()),
                                    obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data, 'POINT')
              for obj in (fine, coarse)}
    assert pieces["Fine"].groups is None and pieces["Fine"].size == len(fine.data.vertices)
    assert pieces["Coarse"].groups is not None and pieces["Coarse"].size > len(coarse.data.vertices)
