# SPDX-License-Identifier: GPL-3.0-or-later
"""Live relighting: the live objects are re-baked whenever a light changes or one of them moves.

A depsgraph handler only notes that a re-bake is wanted, and a timer runs it: a burst of
updates (a light dragged across the viewport) before the timer fires makes one re-bake.
The handler looks only at lights and at the live objects' transforms; the re-bake's own
writes are geometry updates of the live meshes, so it never reacts to them.  Geometry
comes from the cache, so a re-bake reads nothing from Blender.  The handler is removed
when live relighting is turned off, when the add-on is unregistered and when a file loads.
"""

import collections
import time

import bpy
from bpy.app.handlers import persistent

from ...kernels.methods import MethodSpec
from .errors import BakeError
from .settings import BakeSettings
from .pipeline import bake

HISTORY = 12  # re-bake rates kept per method, for the panel


class LiveRelight:
    def __init__(self):
        self.objects = []
        self.pending = False
        self.rebakes = 0
        self.error = ""
        self.rates = collections.defaultdict(lambda: collections.deque(maxlen=HISTORY))

    @property
    def running(self):
        return _on_depsgraph_update in bpy.app.handlers.depsgraph_update_post

    def start(self, objects):
        self.objects = [obj.name for obj in objects]
        self.error = ""
        if not self.running:
            bpy.app.handlers.depsgraph_update_post.append(_on_depsgraph_update)

    def stop(self):
        if self.running:
            bpy.app.handlers.depsgraph_update_post.remove(_on_depsgraph_update)
        if bpy.app.timers.is_registered(run_pending):
            bpy.app.timers.unregister(run_pending)
        self.pending = False

    def note_updates(self, depsgraph):
        """Ask for a re-bake when a light changed or a live object moved."""
        live = set(self.objects)
        for update in depsgraph.updates:
            original = update.id.original
            if isinstance(original, bpy.types.Light):
                return self.request()
            if isinstance(original, bpy.types.Object) and (
                    original.type == 'LIGHT' or (update.is_updated_transform and original.name in live)):
                return self.request()

    def request(self):
        self.pending = True
        if not bpy.app.timers.is_registered(run_pending):
            bpy.app.timers.register(run_pending, first_interval=0.0)

    def rebake(self, context):
        """The pending re-bake, with the scene's current settings; its rate goes to the history."""
        self.pending = False
        settings = BakeSettings.from_properties(context.scene.lambert_bake)
        objects = [bpy.data.objects[name] for name in self.objects if name in bpy.data.objects]
        start = time.perf_counter()
        try:
            bake(context, settings, objects)
        except BakeError as error:
            self.error = str(error)
            self.stop()
            return
        label = MethodSpec(settings.method, settings.table_size, settings.rounding).label
        self.rates[label].append(1.0 / max(time.perf_counter() - start, 1e-9))
        self.rebakes += 1


LIVE = LiveRelight()


def run_pending():
    """The timer: run the one re-bake that the updates since the last one asked for."""
    if LIVE.pending:
        LIVE.rebake(bpy.context)
    return None


@persistent
def _on_depsgraph_update(scene, depsgraph):
    LIVE.note_updates(depsgraph)


@persistent
def _on_load(*_):
    LIVE.stop()


def register():
    if _on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(_on_load)


def unregister():
    LIVE.stop()
    if _on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_on_load)
