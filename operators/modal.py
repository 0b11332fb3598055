# SPDX-License-Identifier: GPL-3.0-or-later
"""Long operators run as the engine's jobs: to the end in ``execute`` (scripts, ``blender
-b``), or in the UI as a modal job that a timer steps, with what it does and
how far in the status bar and the window's progress, and that Esc cancels having changed
nothing."""

import bpy
from bpy.app.translations import pgettext_iface as iface_

from ..engine import BakeError, report_text

STEP_SECONDS = 0.1   # work between two looks at the events: Esc is seen within a step of this


class JobOperator:
    """Mixin: the operator makes its job with ``start(context)`` (a BakeError refuses it) and
    reports its result with ``finish(context, result)``.  ``short_steps`` while someone may
    press Esc."""
    _job = _timer = None
    short_steps = False

    def execute(self, context):
        return self._run(context, lambda job: job.run())

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            self.short_steps = True
            self._job = self.start(context)
            self._job.step()   # the checks: bad input is refused at once, as by execute
        except BakeError as error:
            self.report({'ERROR'}, report_text(error.message))
            return {'CANCELLED'}
        manager = context.window_manager
        self._timer = manager.event_timer_add(0.01, window=context.window)
        manager.modal_handler_add(self)
        manager.progress_begin(0, 100)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC':
            try:
                self._job.cancel()
            finally:
                self._end(context)
            self.report({'WARNING'}, report_text("Cancelled: nothing was changed"))
            return {'CANCELLED'}
        if event.type != 'TIMER':
            return {'RUNNING_MODAL'}   # the scene stays as the job read it
        try:
            running = self._job.run_for(STEP_SECONDS)
        except BakeError as error:
            self._end(context)
            self.report({'ERROR'}, report_text(error.message))
            return {'CANCELLED'}
        except BaseException:
            self._end(context)
            raise
        if running:
            context.workspace.status_text_set(f"{iface_(self.bl_label, 'Operator')}: {self._job.text} "
                                              f"({report_text('Esc to cancel')})")
            context.window_manager.progress_update(int(100 * self._job.status[1]))
            return {'RUNNING_MODAL'}
        self._end(context)
        return self.finish(context, self._job.result)

    def _run(self, context, run):
        try:
            result = run(self.start(context))
        except BakeError as error:
            self.report({'ERROR'}, report_text(error.message))
            return {'CANCELLED'}
        return self.finish(context, result)

    def _end(self, context):
        manager = context.window_manager
        manager.event_timer_remove(self._timer)
        manager.progress_end()
        context.workspace.status_text_set(None)
