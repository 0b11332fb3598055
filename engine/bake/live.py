# SPDX-License-Identifier: GPL-3.0-or-later
"""Live relighting: the live objects are re-baked whenever the light on them may have changed.
See docs/design.md."""

import collections
import time

import bpy

from ...kernels.methods import MethodSpec
from ..rays.visibility import KeptVisibility
from ..errors import BakeError, Message
from ..scene.changes import CHANGES, SHADOWLESS
from .pipeline import bake
from ..options import BakeSettings

# Datablocks whose every update may change the light (a world's nodes update it, and its image).
_RELIGHTING_TYPES = (bpy.types.Light, bpy.types.World, bpy.types.Image, bpy.types.Collection, bpy.types.Scene)
HISTORY = 12          # re-bake rates kept per method, for the panel
EDIT_MODE_POLL = 0.25  # seconds between looks at a paused relighting's objects


class LiveRelight:
    def __init__(self):
        self.objects = {}          # session_uid -> the name it had, for messages
        self.scene = None          # the session_uid of the scene it relights, and its name
        self.running = False
        self.pending = False
        self.paused = False
        self._baking = False
        self.rebakes = 0
        self.message = ""
        self.visibility = KeptVisibility()   # each light's shadows and the world's light, cast again on a change
        self.bases = {}   # each attribute's values before the session's first bake: what the blend modes start from
        self.rates = collections.defaultdict(lambda: collections.deque(maxlen=HISTORY))

    def start(self, context, settings, objects):
        """Bake ``objects`` once (which checks everything: a BakeError stops nothing), then
        follow them; returns the first bake's BakeResult."""
        self.bases = {}
        result = self._bake(context, settings, objects)
        self.objects = {obj.session_uid: obj.name for obj in objects}
        self.scene = (context.scene.session_uid, context.scene.name)
        self.message = ""
        self.paused = False
        self.running = True
        return result

    def _bake(self, context, settings, objects):
        """A bake, whose own updates (it evaluates its writes before it returns) ask for no
        re-bake; the cache still hears of the edits the bake's evaluations bring in."""
        self._baking = True
        try:
            return bake(context, settings, objects, kept=self.visibility, bases=self.bases)
        finally:
            self._baking = False

    def stop(self, message=""):
        self.running = False
        for timer in (run_pending, _watch_edit_mode):
            if bpy.app.timers.is_registered(timer):
                bpy.app.timers.unregister(timer)
        self.pending = self.paused = False
        self.message = message
        self.visibility.close()
        self.bases = {}

    # What ``scene.changes.CHANGES`` tells it.
    @property
    def interested(self):
        return self.running and not self._baking

    def updated(self, scene, updates):
        if self.scene is not None and scene.session_uid != self.scene[0]:
            self.request()   # another scene is shown: the re-bake stops relighting, saying so
        else:
            self.note_updates(updates)

    def frame_changed(self):
        """A frame change moves what is animated, and Blender reports it to no depsgraph update handler."""
        if self.running:
            self.request()

    def loaded(self):
        self.stop()

    def undone(self):
        """Undoing past the toggle stops relighting; otherwise the restored state is re-baked."""
        if not self.running:
            return
        self.visibility.close()   # the undo took the ray engine's datablocks with it
        if not bpy.context.scene.lambert_bake.live:
            self.stop()
        else:
            self.request()

    def note_updates(self, updates):
        """Ask for a re-bake when a light, the world, a collection, the scene or a live object changed."""
        for update in updates:
            original = update.id.original
            lights_or_casts = isinstance(original, bpy.types.Object) and (
                original.type not in SHADOWLESS - {'LIGHT'} or original.session_uid in self.objects)
            if isinstance(original, _RELIGHTING_TYPES) or lights_or_casts:
                return self.request()

    def request(self):
        self.pending = True
        if not self.paused and not bpy.app.timers.is_registered(run_pending):
            bpy.app.timers.register(run_pending, first_interval=0.0)

    def live_objects(self, scene):
        """The live objects, by identity, while they and the window's ``scene`` are those it
        started with; else relighting stops with a message, and None."""
        if scene.session_uid != self.scene[0]:
            self.stop(Message("Live relighting stopped: the window shows the scene '{scene}', not '{relit}', which "
                              "it relights", scene=scene.name, relit=self.scene[1]))
            return None
        found = {obj.session_uid: obj for obj in bpy.data.objects if obj.session_uid in self.objects}
        missing = [name for uid, name in self.objects.items() if uid not in found]
        if missing:
            self.stop(Message("Live relighting stopped: '{name}' was deleted", name=missing[0]))
            return None
        outside = [obj.name for obj in found.values() if scene.objects.get(obj.name) != obj]
        if outside:
            self.stop(Message("Live relighting stopped: '{name}' left the scene '{scene}'", name=outside[0],
                              scene=scene.name))
            return None
        return [found[uid] for uid in self.objects]

    def rebake(self, context):
        """The pending re-bake, with the scene's current settings; its rate goes to the history."""
        self.pending = False
        objects = self.live_objects(context.scene)
        if objects is None:
            return
        editing = [obj.name for obj in objects if obj.mode == 'EDIT']
        if editing:
            self.pause(Message("Live relighting paused: '{name}' is in Edit Mode", name=editing[0]))
            return
        settings = BakeSettings.from_properties(context.scene.lambert_bake)
        start = time.perf_counter()
        try:
            self._bake(context, settings, objects)
        except BakeError as error:
            self.stop(error.message)
            return
        label = MethodSpec(settings.method, settings.table_size, settings.rounding).label
        self.rates[label].append(1.0 / max(time.perf_counter() - start, 1e-9))
        self.rebakes += 1

    def pause(self, message):
        self.paused, self.message = True, message
        if not bpy.app.timers.is_registered(_watch_edit_mode):
            bpy.app.timers.register(_watch_edit_mode, first_interval=EDIT_MODE_POLL)

    def resume_if_editing_ended(self):
        """The slow timer's look: once no live object is in Edit Mode, re-bake."""
        objects = self.live_objects(bpy.context.scene)
        if objects is None or any(obj.mode == 'EDIT' for obj in objects):
            return objects is not None
        self.paused, self.message = False, ""
        self.request()
        return False


LIVE = LiveRelight()


def run_pending():
    """The timer: run the one re-bake that the updates since the last one asked for."""
    if LIVE.pending and not LIVE.paused:
        LIVE.rebake(bpy.context)
    return None


def _watch_edit_mode():
    return EDIT_MODE_POLL if LIVE.resume_if_editing_ended() else None


def register():
    CHANGES.subscribe(LIVE)


def unregister():
    LIVE.stop()
    CHANGES.unsubscribe(LIVE)
