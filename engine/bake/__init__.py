# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake, as named stages (``pipeline``), and what runs it again and again.

- ``pipeline``: plan, read, light, shade, blend and write; ``bake`` runs them in turn.
- ``live``: live relighting, re-bakes when the light on the live objects may have changed.
- ``job``: ``Job``, a bake or a comparison run a step at a time and cancelled having changed nothing.
"""
