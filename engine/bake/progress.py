# SPDX-License-Identifier: GPL-3.0-or-later
"""Progress of long work: counted steps, shown in the status bar or on the command line."""

from contextlib import contextmanager


class Progress:
    """Counts steps towards ``total`` and reports each to an optional ``callback(done, total)``."""

    def __init__(self, callback, total):
        self.callback, self.total, self.done = callback, total, 0

    def advance(self):
        self.done += 1
        if self.callback:
            self.callback(self.done, self.total)


@contextmanager
def window_progress(context):
    """Window-manager progress for the duration; yields a ``progress(done, total)`` callback."""
    window_manager = context.window_manager
    window_manager.progress_begin(0, 100)
    try:
        yield lambda done, total: window_manager.progress_update(100 * done // total)
    finally:
        window_manager.progress_end()
