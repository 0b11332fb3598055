# SPDX-License-Identifier: GPL-3.0-or-later
"""The modal path of Bake, Bake All and Compare (operators/modal.py), driven by events as the
window manager would send them: Esc cancels having changed nothing, the end reports, an
error refuses, and every path gives back the timer, the progress and the status bar."""

import types

import bpy
import pytest

from helpers import add_light, add_sphere, select_only
from lambert_bake.engine import BakeError, BakeSettings, Job, bake_steps
from lambert_bake.operators import modal
from test_jobs import snapshot


class WindowManager:
    def __init__(self):
        self.timers, self.handlers, self.progress = [], [], []

    def event_timer_add(self, step, window):
        self.timers.append("timer")
        return "timer"

    def event_timer_remove(self, timer):
        self.timers.remove(timer)

    def modal_handler_add(self, operator):
        self.handlers.append(operator)

    def progress_begin(self, low, high):
        self.progress.append('begin')

    def progress_update(self, value):
        assert 0 <= value <= 100

    def progress_end(self):
        self.progress.append('end')


class Operator(modal.JobOperator):
    """The mixin on a plain class: what the Bake operator's ``start`` and ``finish`` do."""
    bl_label = "Bake Lambert Lighting"

    def __init__(self, make_job):
        self.make_job, self.reports, self.result = make_job, [], None

    def start(self, context):
        return self.make_job()

    def finish(self, context, result):
        self.result = result
        return {'FINISHED'}

    def report(self, kind, text):
        self.reports.append((kind, text))


@pytest.fixture
def window(scene, monkeypatch):
    """A context with a window, its manager and status bar; Blender as if not in the background."""
    monkeypatch.setattr(modal, 'bpy', types.SimpleNamespace(app=types.SimpleNamespace(background=False)))
    monkeypatch.setattr(modal, 'STEP_SECONDS', 0.0)   # one step per timer event
    status = []
    context = types.SimpleNamespace(window=object(), window_manager=WindowManager(),
                                    workspace=types.SimpleNamespace(status_text_set=status.append))
    sphere = add_sphere()
    add_light('SUN', target=(0.3, 0.2, -1.0), energy=2.0, angle=0.1)
    select_only(sphere)
    return context, status


def event(kind):
    return types.SimpleNamespace(type=kind)


def job():
    return Job(bake_steps(bpy.context, BakeSettings(shadows=True, world=False, shadow_samples=8)))


def released(context, status):
    manager = context.window_manager
    return not manager.timers and manager.progress == ['begin', 'end'] and status[-1] is None


def test_esc_cancels_having_changed_nothing_and_gives_everything_back(window):
    context, status = window
    before = snapshot()
    operator = Operator(job)
    assert operator.invoke(context, event('LEFTMOUSE')) == {'RUNNING_MODAL'}
    assert operator.modal(context, event('MOUSEMOVE')) == {'RUNNING_MODAL'}   # events wait for the job
    assert operator.modal(context, event('ESC')) == {'CANCELLED'}
    assert snapshot() == before and released(context, status)
    assert operator.reports == [({'WARNING'}, "Cancelled: nothing was changed")]


def test_timer_events_run_the_job_to_its_end(window):
    context, status = window
    operator = Operator(job)
    operator.invoke(context, event('LEFTMOUSE'))
    answers = []
    while not answers or answers[-1] == {'RUNNING_MODAL'}:
        answers.append(operator.modal(context, event('TIMER')))
    assert answers[-1] == {'FINISHED'} and operator.result.elements == len(bpy.context.active_object.data.vertices)
    assert any("Bake Lambert Lighting: " in text for text in status if text) and released(context, status)


def test_bad_input_is_refused_at_once_and_a_failing_step_gives_everything_back(window):
    context, status = window
    bpy.ops.object.select_all(action='DESELECT')
    operator = Operator(job)
    assert operator.invoke(context, event('LEFTMOUSE')) == {'CANCELLED'}   # no mesh selected
    assert operator.reports[0][0] == {'ERROR'} and not context.window_manager.timers

    def failing():
        yield "Reading the scene", 0.0
        raise RuntimeError("a render failed")
    operator = Operator(lambda: Job(failing()))
    operator.invoke(context, event('LEFTMOUSE'))
    with pytest.raises(RuntimeError, match="a render failed"):
        operator.modal(context, event('TIMER'))
    assert released(context, status)


def test_a_job_in_the_ui_takes_short_steps_and_one_from_a_script_does_not(window):
    """Short steps (ray trees built a step apart) cost each ray more: only where Esc may come."""
    context, _ = window
    taken = []

    class Recording(Operator):
        def start(self, context):
            taken.append(self.short_steps)
            return super().start(context)
    Recording(job).invoke(context, event('LEFTMOUSE'))
    Recording(job).execute(context)
    assert taken == [True, False]
