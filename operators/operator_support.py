# SPDX-License-Identifier: GPL-3.0-or-later
"""What every Lambert Bake operator shares: Object Mode, progress in the status bar."""

from contextlib import contextmanager


class ObjectModeOperator:
    """Mixin: the operator runs in Object Mode only; ``action`` names it in the message."""
    action = "run"

    @classmethod
    def poll(cls, context):
        if context.mode != 'OBJECT':
            cls.poll_message_set(f"Switch to Object Mode to {cls.action}")
            return False
        return True


@contextmanager
def window_progress(context):
    """Window-manager progress for the duration; yields a ``progress(done, total)`` callback."""
    window_manager = context.window_manager
    window_manager.progress_begin(0, 100)
    try:
        yield lambda done, total: window_manager.progress_update(100 * done // total)
    finally:
        window_manager.progress_end()
