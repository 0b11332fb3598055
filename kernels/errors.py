# SPDX-License-Identifier: GPL-3.0-or-later
"""Messages kept as templates and fields, and the kernels' error of bad input.

Blender translates a message only by its exact text, so the template is looked up and
filled afterwards (``engine.errors.report_text``); pure Python, for the kernels and the engine."""


class Message(str):
    """The English message ``template.format(**fields)``, keeping ``template`` and ``fields``
    (a field that is a Message is translated too)."""

    def __new__(cls, template, **fields):
        message = super().__new__(cls, template.format(**fields))
        message.template, message.fields = template, fields
        return message

    @classmethod
    def of(cls, error):
        """An InputError's message."""
        template, fields = error.args
        return cls(template, **fields)


class InputError(ValueError):
    """Bad input the kernels refuse: its args are ``(template, fields)``, and ``str()`` is
    the English message."""

    def __init__(self, template, **fields):
        super().__init__(template, fields)

    def __str__(self):
        return str(Message.of(self))
