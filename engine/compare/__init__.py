# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison: every chosen method through the bake's own stages, measured, rendered and
reported, as the paper evaluates its methods; and the side-by-side view of the results.

- ``run``: the comparison itself (``compare``).
- ``records``: the method list and the last results, kept in the scene's settings.
- ``renders``: Workbench renders of color attributes, and camera framing.
- ``images``: images through OpenImageIO: read, compare (eq. 6), difference, write.
- ``figures``: the contact sheet and the chart; ``text``: their labels.
- ``reports``: ``report.json`` and ``report.md``; ``files``: the run's folder and file names.
- ``side_by_side``: the copies laid out in a row, and solo.
"""
