# SPDX-License-Identifier: GPL-3.0-or-later
"""Progress of long work in counted steps, for a callback (the command line prints them)."""


class Progress:
    """Counts steps towards ``total`` and reports each to an optional ``callback(done, total)``."""

    def __init__(self, callback, total):
        self.callback, self.total, self.done = callback, total, 0

    def advance(self):
        self.done += 1
        if self.callback:
            self.callback(self.done, self.total)
