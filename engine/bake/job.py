# SPDX-License-Identifier: GPL-3.0-or-later
"""Long work a step at a time: a bake or a comparison as a job that a modal operator's
timer, the command line or a test drives with ``step()``, and stops with ``cancel()``."""

import time


class Job:
    """Runs ``steps`` (a generator yielding ``(what, fraction done)`` and returning the
    work's result) one step at a time.  ``cancel()`` closes it: the work's own cleanup runs
    (its temporary data removed) and nothing of the file has changed: a bake writes only in
    its last step, a comparison puts back what it wrote."""

    def __init__(self, steps):
        self._steps = steps
        self.status = ("Starting", 0.0)
        self.result = None
        self.done = self.cancelled = False

    def step(self):
        """Run the next step; False once the work is done (``result`` holds what it gave)."""
        if self.done:
            return False
        try:
            self.status = next(self._steps)
        except StopIteration as end:
            self.result, self.done = end.value, True
            return False
        except BaseException:
            self.done = True
            raise
        return True

    def run_for(self, seconds):
        """Steps for about ``seconds`` (at least one); False once the work is done."""
        until = time.perf_counter() + seconds
        while self.step():
            if time.perf_counter() >= until:
                return True
        return False

    def run(self):
        """Every step to the end: the work's result."""
        while self.step():
            pass
        return self.result

    def cancel(self):
        """Stop the work where it is, having changed nothing."""
        if not self.done:
            self._steps.close()
        self.done = self.cancelled = True

    @property
    def text(self):
        what, fraction = self.status
        return f"{what}: {fraction:.0%}"
