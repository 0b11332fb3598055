# SPDX-License-Identifier: GPL-3.0-or-later
"""Messages in the user's language: Blender translates a text only when it is a msgid exactly,
so a Message's template is translated and then filled."""

from bpy.app.translations import pgettext_rpt as rpt_

from ..engine import Message


def report_text(message):
    """``message`` in the user's language: a Message's template translated, then filled with
    its fields (those that are Messages translated the same way); any other text translated whole."""
    if not isinstance(message, Message):
        return rpt_(message)
    fields = {name: report_text(value) if isinstance(value, Message) else value
              for name, value in message.fields.items()}
    return rpt_(message.template).format(**fields)
