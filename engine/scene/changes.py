# SPDX-License-Identifier: GPL-3.0-or-later
"""The one owner of invalidation: Blender's depsgraph, undo, redo, frame and file-load
handlers, told in turn to each keeper of something read from the file.  See docs/design.md."""

from contextlib import contextmanager

import bpy
from bpy.app.handlers import persistent

from .rendered import is_temporary

# Object types whose changes cannot change a shadow; any other may (a mesh, an instancer
# Empty, a point cloud, an armature that deforms a mesh).
SHADOWLESS = {'LIGHT', 'CAMERA', 'SPEAKER', 'LIGHT_PROBE'}


class Changes:
    def __init__(self):
        self._keepers = []
        self._looking_away = False
        self.shadow_changes = 0

    def subscribe(self, keeper):
        if keeper not in self._keepers:
            self._keepers.append(keeper)

    def unsubscribe(self, keeper):
        if keeper in self._keepers:
            self._keepers.remove(keeper)

    @contextmanager
    def own_updates(self):
        """While the engine evaluates the depsgraph after its own writes, updates are not changes."""
        before, self._looking_away = self._looking_away, True
        try:
            yield
        finally:
            self._looking_away = before

    def _tell(self, event, *arguments):
        for keeper in list(self._keepers):
            method = getattr(keeper, event, None)
            if method is not None:
                method(*arguments)

    def updated(self, scene, updates):
        if self._looking_away or is_temporary(scene):
            return
        keepers = [keeper for keeper in self._keepers if getattr(keeper, 'interested', False)]
        if not keepers or any(_may_change_a_shadow(update.id.original) for update in updates):
            self.shadow_changes += 1   # nobody looks: whatever was kept is of no use
        for keeper in keepers:
            keeper.updated(scene, updates)

    def undone(self):
        self.shadow_changes += 1
        self._tell('undone')

    def frame_changed(self, scene):
        if is_temporary(scene):   # the engine's own reading renders at the user's frame
            return
        self.shadow_changes += 1   # what is animated moves without an edit
        self._tell('frame_changed')

    def loaded(self):
        self.shadow_changes += 1
        self._tell('loaded')


def _may_change_a_shadow(original):
    """Any update of an object that can cast (its Shadow switch too), a collection or the scene."""
    return isinstance(original, (bpy.types.Collection, bpy.types.Scene)) or (
        isinstance(original, bpy.types.Object) and original.type not in SHADOWLESS)


CHANGES = Changes()


@persistent
def _on_depsgraph_update(scene, depsgraph):
    CHANGES.updated(scene, depsgraph.updates)


@persistent
def _on_undo(*_):
    CHANGES.undone()


@persistent
def _on_frame_change(scene, *_):
    CHANGES.frame_changed(scene)


@persistent
def _on_load(*_):
    CHANGES.loaded()


_HANDLERS = ((bpy.app.handlers.depsgraph_update_post, _on_depsgraph_update),
             (bpy.app.handlers.undo_post, _on_undo),
             (bpy.app.handlers.redo_post, _on_undo),
             (bpy.app.handlers.frame_change_post, _on_frame_change),
             (bpy.app.handlers.load_post, _on_load))


def watching():
    """Whether the handler that tells of changes is in place (without it, nothing kept is trusted)."""
    return _on_depsgraph_update in bpy.app.handlers.depsgraph_update_post


def register():
    for handlers, handler in _HANDLERS:
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    for handlers, handler in _HANDLERS:
        if handler in handlers:
            handlers.remove(handler)
