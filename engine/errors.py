# SPDX-License-Identifier: GPL-3.0-or-later
"""The engine's one error: bad input, raised before anything is changed.  Its messages are
``Message``s (kernels.errors: pure Python, so the kernels' errors carry them too), put in the
user's language by ``report_text`` for the operators and panels."""

from bpy.app.translations import pgettext_rpt as rpt_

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


def report_text(message):
    """``message`` in the user's language: Blender translates a text only when it is a msgid
    exactly, so a Message's template is translated and then filled with its fields (those
    that are Messages translated the same way); any other text is translated whole."""
    if not isinstance(message, Message):
        return rpt_(message)
    fields = {name: report_text(value) if isinstance(value, Message) else value
              for name, value in message.fields.items()}
    return rpt_(message.template).format(**fields)
