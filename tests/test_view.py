# SPDX-License-Identifier: GPL-3.0-or-later
"""Side by side, solo and live relighting, through their operators and real depsgraph updates."""

import bpy
from mathutils import Euler, Matrix, Vector
import numpy as np
import pytest

from helpers import (add_light, add_sphere, analytic_point, analytic_spot, cycles_vertices, read_colors, select_only,
                     set_method_list)
from lambert_bake.engine.bake import live as live_module
from lambert_bake.engine import LIVE

needs_oiio = pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'),
                                reason="comparing needs OpenImageIO, which this bpy module does not expose")


def datablock_counts():
    return {name: len(getattr(bpy.data, name)) for name in
            ('objects', 'meshes', 'curves', 'collections', 'cameras', 'images', 'materials', 'fonts')}


def object_state(obj):
    attributes = {}
    for attribute in obj.data.attributes:
        if attribute.data_type in ('FLOAT_COLOR', 'FLOAT_VECTOR'):
            field, width = ('color', 4) if attribute.data_type == 'FLOAT_COLOR' else ('vector', 3)
            values = np.empty(len(attribute.data) * width, np.float32)
            attribute.data.foreach_get(field, values)
            attributes[attribute.name] = values.tobytes()
    colors = obj.data.color_attributes
    return (obj.name, obj.data.name, tuple(map(tuple, obj.matrix_world)), attributes,
            colors.active_color_name, colors.default_color_name, obj.select_get())


@pytest.fixture
def compared(scene, tmp_path):
    sphere = add_sphere(segments=48, rings=24)
    add_light('POINT', location=(2.0, -3.0, 2.0), energy=400.0)
    add_light('SUN', target=(-0.5, 0.3, -1.0), energy=1.0)
    select_only(sphere)
    set_method_list(scene, (('REFERENCE', 2001), ('INTEGRATED', 21), ('SQRT_TABLE', 201)))
    assert bpy.ops.lambert_bake.compare(directory=str(tmp_path)) == {'FINISHED'}
    return sphere


def view_spaces():
    return [area.spaces.active for window in bpy.context.window_manager.windows for area in window.screen.areas
            if area.type == 'VIEW_3D']


def front_view():
    """Every viewport looking along +Y (right is +X, up is +Z)."""
    for space in view_spaces():
        space.region_3d.view_rotation = Matrix(((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))).to_quaternion()


def box(obj):
    corners = [obj.matrix_world @ Vector(corner) for corner in obj.bound_box]
    return np.min(corners, axis=0), np.max(corners, axis=0)


def overlap(a, b):
    return bool(np.all(a[0] <= b[1]) and np.all(b[0] <= a[1]))


def in_view(region, obj):
    """Whether every corner of the object's bounding box is within the viewport's narrowest
    field, that of its 50 mm lens across 36 mm (Blender's viewport sees wider)."""
    view = region.view_rotation.to_matrix()
    eye = region.view_location + view.col[2] * region.view_distance
    limit = 18.0 / 50.0
    for corner in obj.bound_box:
        ray = obj.matrix_world @ Vector(corner) - eye
        depth = -ray.dot(view.col[2])
        if depth <= 0.0 or abs(ray.dot(view.col[0])) > limit * depth or abs(ray.dot(view.col[1])) > limit * depth:
            return False
    return True


@needs_oiio
def test_side_by_side_is_laid_out_and_removed_without_a_trace(compared):
    scene = bpy.context.scene
    spaces = view_spaces()
    shading_before = [(space.shading.type, space.shading.color_type) for space in spaces]
    views_before = [(tuple(space.region_3d.view_location), space.region_3d.view_distance) for space in spaces]
    counts, state = datablock_counts(), object_state(compared)
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    layout = scene.lambert_bake.side_by_side
    copies = [obj for obj in layout.objects if obj.type == 'MESH']
    labels = [obj for obj in layout.objects if obj.type == 'FONT']
    assert len(copies) == len(labels) == 3
    assert [copy.data.color_attributes.active_color_name for copy in copies] == [
        "LambertBake_REFERENCE", "LambertBake_INTEGRATED_21", "LambertBake_SQRT_TABLE_201"]
    assert all(copy.data is not compared.data for copy in copies)
    assert "INTEGRATED 21" in labels[1].data.body and "eq. 6" in labels[1].data.body
    assert all((space.shading.type, space.shading.color_type) == ('SOLID', 'VERTEX') for space in spaces)
    with pytest.raises(RuntimeError, match="already shown"):
        bpy.ops.lambert_bake.side_by_side()
    assert bpy.ops.lambert_bake.side_by_side_clear() == {'FINISHED'}
    assert datablock_counts() == counts
    assert object_state(compared) == state
    assert [(space.shading.type, space.shading.color_type) for space in spaces] == shading_before
    assert [(tuple(space.region_3d.view_location), space.region_3d.view_distance) for space in spaces] == views_before
    assert scene.lambert_bake.side_by_side is None


@needs_oiio
def test_removing_side_by_side_keeps_what_the_user_put_in_its_collection(compared):
    scene = bpy.context.scene
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    layout = scene.lambert_bake.side_by_side
    layout.objects.link(compared)   # the original, dragged in as well
    guest = add_sphere("Guest", location=(0.0, 5.0, 0.0))
    for owner in list(guest.users_collection):
        owner.objects.unlink(guest)
    layout.objects.link(guest)      # only in the layout's collection
    assert bpy.ops.lambert_bake.side_by_side_clear() == {'FINISHED'}
    assert bpy.data.objects.get(compared.name) == compared and bpy.data.objects.get("Guest") == guest
    assert scene.objects.get("Guest") == guest and scene.objects.get(compared.name) == compared


@needs_oiio
def test_a_duplicate_of_a_layout_copy_is_the_users(compared):
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    layout = bpy.context.scene.lambert_bake.side_by_side
    copy = next(obj for obj in layout.objects if obj.type == 'MESH')
    duplicate = copy.copy()   # what Shift+D makes: the tag is copied, the name is new
    layout.objects.link(duplicate)
    assert bpy.ops.lambert_bake.side_by_side_clear() == {'FINISHED'}
    assert bpy.data.objects.get(duplicate.name) == duplicate
    assert duplicate.name in lambert_bake_all()


@needs_oiio
def test_side_by_side_copies_do_not_move_and_bake_all_skips_them(compared):
    compared.keyframe_insert('location', frame=1)
    compared.location.x += 4.0
    compared.keyframe_insert('location', frame=20)
    compared.constraints.new('LIMIT_LOCATION')
    bpy.context.scene.frame_set(1)
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    copies = [obj for obj in bpy.context.scene.lambert_bake.side_by_side.objects if obj.type == 'MESH']
    places = [tuple(copy.matrix_world.translation) for copy in copies]
    assert all(copy.animation_data is None and not copy.constraints for copy in copies)
    bpy.context.scene.frame_set(20)
    assert [tuple(copy.matrix_world.translation) for copy in copies] == places
    result = lambert_bake_all()
    assert compared.name in result and not any(copy.name in result for copy in copies)


def lambert_bake_all():
    """The objects Bake All bakes, from its report."""
    from lambert_bake.engine import BakeSettings, bake
    from lambert_bake.engine import view_layer_meshes
    return bake(bpy.context, BakeSettings(shadows=False), view_layer_meshes(bpy.context.view_layer)).objects


@needs_oiio
def test_side_by_side_stands_beyond_everything_in_view_with_labels_facing_it(compared):
    """The demo's trouble: a floor under the sphere and a block beside it, the view from the
    front and the right."""
    bpy.ops.mesh.primitive_plane_add(size=12.0, location=(0.0, 0.0, -1.0))
    bpy.ops.mesh.primitive_cube_add(size=1.5, location=(2.5, 1.5, 0.0))
    scene_objects = [obj for obj in bpy.context.view_layer.objects if obj.type == 'MESH']
    select_only(compared)
    region = view_spaces()[0].region_3d
    region.view_rotation = Euler((1.1, 0.0, 0.6)).to_quaternion()
    view = region.view_rotation.to_matrix()
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    layout = list(bpy.context.scene.lambert_bake.side_by_side.objects)
    for obj in layout:
        assert not any(overlap(box(obj), box(other)) for other in scene_objects), obj.name
        assert in_view(region, obj), obj.name
    copies = [obj for obj in layout if obj.type == 'MESH']
    along = [copy.matrix_world.translation.dot(view.col[0]) for copy in copies]
    assert along == sorted(along)
    for label in (obj for obj in layout if obj.type == 'FONT'):
        facing = label.matrix_world.to_3x3().normalized().col[2]
        assert facing.dot(view.col[2]) > 0.999   # the text's face turned to the viewer
        others = [other for other in layout if other.type == 'FONT' and other is not label]
        assert not any(overlap(box(label), box(other)) for other in others)
    bpy.ops.lambert_bake.side_by_side_clear()


@needs_oiio
def test_side_by_side_from_a_camera_view_lies_along_the_camera_and_is_undone(compared):
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Shot", bpy.data.cameras.new("Shot"))
    scene.collection.objects.link(camera)
    camera.location = (6.0, -9.0, 4.0)
    camera.rotation_euler = (Vector((0.0, 0.0, 0.0)) - camera.location).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = camera
    region = view_spaces()[0].region_3d
    region.view_perspective = 'CAMERA'
    before = (tuple(region.view_location), region.view_distance, tuple(region.view_rotation))
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    shot = camera.matrix_world.to_3x3().normalized()
    copies = [obj for obj in scene.lambert_bake.side_by_side.objects if obj.type == 'MESH']
    steps = [b.matrix_world.translation - a.matrix_world.translation for a, b in zip(copies, copies[1:])]
    assert all(step.normalized().dot(shot.col[0]) > 0.999 for step in steps)   # along the camera's right
    assert region.view_perspective == 'PERSP' and region.view_rotation.to_matrix().col[2].dot(shot.col[2]) > 0.999
    assert all(in_view(region, obj) for obj in scene.lambert_bake.side_by_side.objects)
    bpy.ops.lambert_bake.side_by_side_clear()
    assert region.view_perspective == 'CAMERA'
    assert (tuple(region.view_location), region.view_distance, tuple(region.view_rotation)) == before


@needs_oiio
def test_side_by_side_render_shows_the_methods_differ(compared, tmp_path):
    """A front orthographic view with one copy every 160 pixels: the copies' slots can be compared
    pixel for pixel, and the original, soloed to REFERENCE, matches the REFERENCE copy exactly."""
    from lambert_bake.engine.compare import images
    from lambert_bake.engine.compare.renders import render_to, setup_attribute_render
    bpy.ops.lambert_bake.solo(attribute="LambertBake_REFERENCE")
    front_view()
    bpy.ops.lambert_bake.side_by_side()
    scene = bpy.context.scene
    spacing = scene.lambert_bake.side_by_side.objects[0].matrix_world.translation.x - compared.location.x
    for label in scene.lambert_bake.side_by_side.objects:
        label.hide_render = label.type == 'FONT'   # slot by slot, only the spheres
    camera = bpy.data.objects.new("Front", bpy.data.cameras.new("Front"))
    scene.collection.objects.link(camera)
    camera.data.type, camera.data.ortho_scale = 'ORTHO', spacing * 4
    camera.location = (compared.location.x + 1.5 * spacing, -10.0, compared.location.z)
    camera.rotation_euler = (np.pi / 2, 0.0, 0.0)
    scene.camera = camera
    setup_attribute_render(scene, (640, 200), anti_aliasing='OFF')
    render_to(scene, tmp_path / "layout.png")
    pixels = images.to_array(images.read_image(tmp_path / "layout.png")).astype(int)
    slots = [pixels[:, 160 * number:160 * (number + 1)] for number in range(4)]
    lit = slots[0].max(axis=2) > 20
    assert lit.mean() > 0.2
    # The REFERENCE copy: the same colors, but for a few pixels that the shifted geometry
    # rasterizes a level apart.
    same = np.abs(slots[1] - slots[0]).max(axis=2)
    assert same.max() <= 1 and (same > 0).mean() < 0.001
    differs = np.abs(slots[2] - slots[1]).max(axis=2) > 0       # INTEGRATED 21
    assert differs[lit].mean() > 0.05
    assert np.abs(slots[3] - slots[1]).max(axis=2)[lit].mean() > 0   # SQRT_TABLE 201 differs a little
    bpy.ops.lambert_bake.side_by_side_clear()


@needs_oiio
def test_solo_flips_the_displayed_attribute(compared):
    for name in ("LambertBake_INTEGRATED_21", "LambertBake_SQRT_TABLE_201", "LambertBake_REFERENCE"):
        assert bpy.ops.lambert_bake.solo(attribute=name) == {'FINISHED'}
        assert compared.data.color_attributes.active_color_name == name
        assert compared.data.color_attributes.default_color_name == name
    with pytest.raises(RuntimeError, match="no color attribute 'Missing'"):
        bpy.ops.lambert_bake.solo(attribute="Missing")


def test_side_by_side_needs_a_comparison(scene):
    sphere = add_sphere()
    select_only(sphere)
    with pytest.raises(RuntimeError, match="run Compare first"):
        bpy.ops.lambert_bake.side_by_side()


# --- live relighting ---------------------------------------------------------------

@pytest.fixture
def live(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(2.0, -2.0, 3.0), energy=300.0)
    select_only(sphere)
    assert bpy.ops.lambert_bake.live_toggle() == {'FINISHED'}
    assert LIVE.running
    yield sphere, light
    LIVE.stop()
    LIVE.rates.clear()


def settle():
    """Let the depsgraph evaluate, as a redraw would; the handler notes what changed."""
    bpy.context.evaluated_depsgraph_get()


def expected_light(sphere, lights):
    """The analytic bake of ``sphere`` under its point and spot lights of radius 0."""
    def lit(positions, normals, faces):
        total = 0.0
        for light in lights:
            color = tuple(light.data.color)
            if light.data.type == 'SPOT':
                total = total + analytic_spot(positions, normals, light, color, faces)
            else:
                total = total + analytic_point(positions, normals, tuple(light.location), light.data.energy, color,
                                               faces)
        return total
    return cycles_vertices(sphere, lit)


def assert_live_colors(sphere):
    lights = [obj for obj in bpy.context.scene.objects if obj.type == 'LIGHT']
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected_light(sphere, lights),
                               rtol=2e-5, atol=1e-7)


def test_live_rebakes_after_a_light_moves_and_does_not_loop(live):
    sphere, light = live
    settle()
    assert not LIVE.pending          # the first bake's own writes ask for nothing
    before = read_colors(sphere.data, "LambertBake")
    rebakes = LIVE.rebakes
    light.location.x -= 3.0
    settle()
    assert LIVE.pending and bpy.app.timers.is_registered(live_module.run_pending)
    light.location.z += 1.0           # a burst of updates ...
    settle()
    live_module.run_pending()         # ... makes one re-bake when the timer fires
    assert LIVE.rebakes == rebakes + 1 and not LIVE.pending
    assert not np.array_equal(before, read_colors(sphere.data, "LambertBake"))
    assert_live_colors(sphere)
    settle()
    assert not LIVE.pending          # its own writes are not a change
    assert LIVE.rates["REFERENCE"][-1] > 0


@pytest.mark.parametrize('change', ['energy', 'color', 'spot', 'move object'])
def test_live_sees_power_color_and_moved_objects(live, change):
    sphere, light = live
    settle()
    if change == 'energy':
        light.data.energy = 50.0
    elif change == 'color':
        light.data.color = (1.0, 0.2, 0.2)
    elif change == 'spot':
        add_light('SPOT', location=(0.0, 0.0, 4.0), energy=200.0, spot_size=0.8)
    else:
        sphere.location.y += 1.0
    settle()
    assert LIVE.pending
    live_module.run_pending()
    assert_live_colors(sphere)
    settle()
    assert not LIVE.pending


def test_live_is_gone_after_stop_unregister_and_file_load(live, tmp_path, addon):
    sphere, light = live
    bpy.ops.lambert_bake.live_toggle()
    assert not LIVE.running
    bpy.ops.lambert_bake.live_toggle()
    assert LIVE.running
    addon.unregister()
    try:
        assert not LIVE.running and not bpy.app.timers.is_registered(live_module.run_pending)
    finally:
        addon.register()
    select_only(bpy.data.objects[sphere.name])
    bpy.ops.lambert_bake.live_toggle()
    assert LIVE.running
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "live.blend"))
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "live.blend"))
    assert not LIVE.running


# --- live relighting follows its objects ---------------------------------------------

def relight():
    """What the viewport does after a change: evaluate (the handler notes it), then the timer."""
    settle()
    live_module.run_pending()


def test_a_renamed_live_object_keeps_relighting_and_its_old_name_is_not_followed(live):
    sphere, light = live
    sphere.name = "Renamed"
    impostor = add_sphere("Sphere", location=(0.0, 3.0, 0.0))
    assert impostor.name == "Sphere"
    light.location.x += 1.0
    relight()
    assert_live_colors(sphere)
    assert "LambertBake" not in impostor.data.color_attributes


def test_relighting_writes_only_to_its_scene_and_stops_when_another_is_shown(live):
    sphere, light = live
    other = bpy.data.scenes.new("Other")
    other.collection.objects.link(sphere)    # the same object, in a second scene too
    bpy.context.window.scene = other
    settle()                                 # the other scene's first evaluation: nothing changed yet
    sphere.location.x += 0.5                 # the artist works there
    relight()
    assert not LIVE.running and "'Other'" in LIVE.message and "'Scene'" in LIVE.message


def test_a_live_object_that_leaves_the_scene_stops_relighting(live):
    sphere, light = live
    keeper = bpy.data.collections.new("Kept")   # not in the scene: the object still exists
    keeper.use_fake_user = True
    keeper.objects.link(sphere)
    bpy.context.scene.collection.objects.unlink(sphere)
    light.location.x += 1.0
    relight()
    assert not LIVE.running and LIVE.message == "Live relighting stopped: 'Sphere' left the scene 'Scene'"


def test_multiply_keeps_the_painting_it_started_from_across_a_rename(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(2.0, -2.0, 3.0), energy=300.0)
    paint = sphere.data.color_attributes.new("LambertBake", 'FLOAT_COLOR', 'POINT')
    paint.data.foreach_set('color', np.tile([0.5, 0.25, 1.0, 1.0], len(sphere.data.vertices)).astype(np.float32))
    scene.lambert_bake.blend_mode = 'MULTIPLY'
    select_only(sphere)
    assert bpy.ops.lambert_bake.live_toggle() == {'FINISHED'}
    try:
        sphere.data.name = "Renamed mesh"
        light.location.x += 1.0
        relight()
        got = read_colors(sphere.data, "LambertBake")[:, :3]
        np.testing.assert_allclose(got, expected_light(sphere, [light]) * [0.5, 0.25, 1.0], rtol=2e-5, atol=1e-7)
    finally:
        LIVE.stop()


def test_deleting_a_live_object_stops_with_a_message(live):
    sphere, light = live
    bpy.data.objects.remove(sphere)
    relight()
    assert not LIVE.running and LIVE.message == "Live relighting stopped: 'Sphere' was deleted"


@pytest.mark.parametrize('how', ['delete', 'hide_render'])
def test_deleting_or_hiding_a_light_rebakes(live, how):
    sphere, light = live
    other = add_light('POINT', "Other", location=(-2.0, 1.0, 2.0), energy=200.0)
    relight()
    assert_live_colors(sphere)
    if how == 'delete':
        bpy.data.objects.remove(other)
    else:
        other.hide_render = True
    relight()
    np.testing.assert_allclose(read_colors(sphere.data, "LambertBake")[:, :3], expected_light(sphere, [light]),
                               rtol=2e-5, atol=1e-7)


def test_edit_mode_pauses_relighting_and_leaving_it_resumes(live):
    sphere, light = live
    bpy.context.view_layer.objects.active = sphere
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        light.location.z += 1.0
        relight()
        assert LIVE.paused and LIVE.message == "Live relighting paused: 'Sphere' is in Edit Mode"
        assert live_module._watch_edit_mode() == live_module.EDIT_MODE_POLL   # still editing: keeps watching
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    sphere.data.vertices[0].co.z += 0.3
    sphere.data.update()
    assert live_module._watch_edit_mode() is None                       # editing ended: resumes
    assert not LIVE.paused and LIVE.message == "" and LIVE.pending
    live_module.run_pending()
    assert_live_colors(sphere)


def test_undo_past_the_toggle_stops_relighting_and_recreates_nothing(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(2.0, -2.0, 3.0), energy=300.0)
    select_only(sphere)
    bpy.ops.ed.undo_push(message="before relighting")
    assert bpy.ops.lambert_bake.live_toggle('EXEC_DEFAULT', True) == {'FINISHED'}   # an undo step
    assert LIVE.running and "LambertBake" in sphere.data.color_attributes
    light.location.x += 1.0
    relight()
    bpy.ops.ed.undo()
    assert not LIVE.running
    sphere, light = bpy.data.objects["Sphere"], bpy.data.objects["Point"]
    assert "LambertBake" not in sphere.data.color_attributes
    light.location.x += 1.0
    relight()
    assert "LambertBake" not in sphere.data.color_attributes


def test_undo_within_relighting_keeps_it_running(scene):
    sphere = add_sphere()
    light = add_light('POINT', location=(2.0, -2.0, 3.0), energy=300.0)
    select_only(sphere)
    bpy.ops.lambert_bake.live_toggle('EXEC_DEFAULT', True)
    try:
        bpy.ops.ed.undo_push(message="light where it was")
        light.location.x += 1.0
        bpy.ops.ed.undo_push(message="light moved")
        bpy.ops.ed.undo()
        assert LIVE.running and LIVE.pending
        live_module.run_pending()
        assert_live_colors(bpy.data.objects["Sphere"])
    finally:
        LIVE.stop()
