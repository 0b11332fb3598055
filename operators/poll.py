# SPDX-License-Identifier: GPL-3.0-or-later
"""The operators' preconditions, for their ``poll()``.

Each helper says why it fails with ``poll_message_set``, as Blender's own operators do:
the button greys out and the message is its tooltip, and a script's call raises it.
"""

from ..engine import Message, report_text


def refuse(cls, message):
    cls.poll_message_set(report_text(message))   # a Message is translated only by its template
    return False


def in_object_mode(cls, context, action):
    return context.mode == 'OBJECT' or refuse(cls, Message("Switch to Object Mode to {action}", action=action))


def active_mesh(cls, context):
    obj = context.active_object
    return (obj is not None and obj.type == 'MESH') or refuse(cls, "Make a mesh the active object")


def in_bake_mode(cls, context, action):
    """Object Mode, or Vertex Paint, where artists also look for color bakes."""
    return context.mode in {'OBJECT', 'PAINT_VERTEX'} or refuse(cls, Message("Switch to Object or Vertex Paint Mode "
                                                                             "to {action}", action=action))


class ObjectModeOperator:
    """Mixin: the operator runs in Object Mode only; ``action`` names it in the message."""
    action = Message("run")

    @classmethod
    def poll(cls, context):
        return in_object_mode(cls, context, cls.action)


class BakeModeOperator:
    """Mixin: the operator runs in Object or Vertex Paint Mode; ``action`` names it."""
    action = Message("bake")

    @classmethod
    def poll(cls, context):
        return in_bake_mode(cls, context, cls.action)
