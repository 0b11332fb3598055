# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake, as named stages (``pipeline``), and what runs it again and again.

- ``pipeline``: plan, read, light, shade, blend and write; ``bake`` runs them in turn.
- ``live``: live relighting, re-bakes when the light on the live objects may have changed.
- ``progress``: counted steps, in the status bar or on the command line.
"""
