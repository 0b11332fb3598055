# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender's conventions: preconditions in poll() with their messages, registration that can
run twice, and handlers that cost nothing while the add-on is unused."""

import bpy
import pytest

from helpers import add_light, add_sphere, select_only, set_method_list


def refused(operator, message):
    """The operator's poll fails (its button greys out) and says why."""
    assert not operator.poll()
    with pytest.raises(RuntimeError, match=f"poll\\(\\) {message}"):
        operator()


def test_side_by_side_and_solo_need_an_active_mesh_with_compared_attributes(scene):
    refused(bpy.ops.lambert_bake.side_by_side, "Make a mesh the active object")
    refused(bpy.ops.lambert_bake.solo, "Make a mesh the active object")
    sphere = add_sphere()
    select_only(sphere)
    refused(bpy.ops.lambert_bake.side_by_side, "'Sphere' has no compared attributes: run Compare first")
    refused(bpy.ops.lambert_bake.solo, "'Sphere' has no compared attributes: run Compare first")
    sphere.data.color_attributes.new("LambertBake_REFERENCE", 'FLOAT_COLOR', 'POINT')
    assert bpy.ops.lambert_bake.side_by_side.poll() and bpy.ops.lambert_bake.solo.poll()
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        refused(bpy.ops.lambert_bake.side_by_side, "Switch to Object Mode to lay out the methods")
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')


def test_one_layout_at_a_time(scene):
    sphere = add_sphere()
    select_only(sphere)
    sphere.data.color_attributes.new("LambertBake_REFERENCE", 'FLOAT_COLOR', 'POINT')
    refused(bpy.ops.lambert_bake.side_by_side_clear, "No side-by-side layout to remove")
    assert bpy.ops.lambert_bake.side_by_side() == {'FINISHED'}
    refused(bpy.ops.lambert_bake.side_by_side, "A side-by-side layout is already shown: remove it first")
    assert bpy.ops.lambert_bake.side_by_side_clear() == {'FINISHED'}


def test_method_list_moves_and_removes_within_its_ends(scene):
    settings = scene.lambert_bake
    assert bpy.ops.lambert_bake.method_remove.poll()          # the paper's list, never filled
    refused(bpy.ops.lambert_bake.method_move_up, "The selected method is already at the top")
    set_method_list(scene, (('REFERENCE', 2001), ('INTEGRATED', 21)))
    settings.compare_method_index = 1
    refused(bpy.ops.lambert_bake.method_move_down, "The selected method is already at the bottom")
    assert bpy.ops.lambert_bake.method_move_up() == {'FINISHED'}
    assert [item.method for item in settings.compare_methods] == ['INTEGRATED', 'REFERENCE']
    assert settings.compare_method_index == 0
    bpy.ops.lambert_bake.method_remove()
    bpy.ops.lambert_bake.method_remove()
    refused(bpy.ops.lambert_bake.method_remove, "The method list is already empty")
    refused(bpy.ops.lambert_bake.method_move_down, "The selected method is already at the bottom")


def test_editing_a_list_never_filled_starts_from_the_papers(scene):
    settings = scene.lambert_bake
    assert not settings.compare_methods_filled
    assert bpy.ops.lambert_bake.method_move_down() == {'FINISHED'}
    labels = [(item.method, item.table_size) for item in settings.compare_methods]
    assert labels[:2] == [('SQRT_TABLE', 21), ('REFERENCE', 2001)] and len(labels) == 7


def our_handlers():
    return [handler for name in dir(bpy.app.handlers) if isinstance(getattr(bpy.app.handlers, name), list)
            for handler in getattr(bpy.app.handlers, name) if handler.__module__.startswith('lambert_bake')]


def test_register_and_unregister_run_twice(addon):
    addon.unregister()
    addon.unregister()
    assert not hasattr(bpy.types.Scene, 'lambert_bake') and not any(cls.is_registered for cls in addon.classes)
    assert our_handlers() == []
    addon.register()
    handlers = our_handlers()
    addon.register()
    assert hasattr(bpy.types.Scene, 'lambert_bake') and all(cls.is_registered for cls in addon.classes)
    assert our_handlers() == handlers


def test_the_depsgraph_handler_does_nothing_while_nothing_is_kept(scene, monkeypatch):
    """Enabling the add-on costs a scene's updates nothing until a bake keeps a mesh; live
    relighting looks at updates only while it runs."""
    from lambert_bake.engine.bake import live
    from lambert_bake.engine.scene.geometry_cache import CACHE
    calls = []
    monkeypatch.setattr(CACHE, 'note_updates', lambda updates: calls.append(len(updates)))
    CACHE.clear()
    sphere = add_sphere()
    sphere.location.x += 1.0
    bpy.context.evaluated_depsgraph_get()
    assert calls == [] and not live.LIVE.interested
    monkeypatch.undo()
    add_light('SUN')
    select_only(sphere)
    bpy.ops.lambert_bake.bake()
    monkeypatch.setattr(CACHE, 'note_updates', lambda updates: calls.append(len(updates)))
    sphere.location.x += 1.0
    bpy.context.evaluated_depsgraph_get()
    assert calls                                        # something is kept: updates are looked at
    monkeypatch.undo()
    bpy.ops.lambert_bake.live_toggle()
    try:
        assert live.LIVE.interested
    finally:
        bpy.ops.lambert_bake.live_toggle()
    assert not live.LIVE.interested
