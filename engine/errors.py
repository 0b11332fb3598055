# SPDX-License-Identifier: GPL-3.0-or-later
"""The engine's one error: bad input, raised before anything is changed.  Its messages are
``Message``s (kernels.errors: pure Python, so the kernels' errors carry them too)."""

from ..kernels.errors import Message


class BakeError(Exception):
    """Bad input, reported to the user as it is; raised before anything is changed.
    ``message`` is the Message of ``template`` and ``fields``; ``str()`` its English text."""

    def __init__(self, template, **fields):
        self.message = Message(template, **fields)
        super().__init__(self.message)

    @classmethod
    def of(cls, input_error):
        """A kernel's InputError as a BakeError of the same message."""
        message = Message.of(input_error)
        return cls(message.template, **message.fields)
