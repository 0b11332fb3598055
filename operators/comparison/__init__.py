# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison engine: every chosen method on the same geometry, measured, rendered and
reported, as the paper evaluates its methods; and the side-by-side view of the results.

- ``run``: the comparison itself (``compare``).
- ``records``: the method list and the last results, kept in the scene's settings.
- ``renders``: Workbench renders of color attributes, and camera framing.
- ``images``: images through OpenImageIO: read, compare (eq. 6), difference, write.
- ``figures``: the contact sheet and the chart; ``text``: their labels.
- ``reports``: ``report.json`` and ``report.md``; ``files``: the run's folder and file names.
- ``side_by_side``: the copies laid out in a row, and solo.

The operators and the command line use ``compare``, ``listed_specs``, ``fill_method_list``,
``record_results`` and ``strict_json`` (the JSON every report and summary is written as).
"""

from .records import fill_method_list, listed_specs, record_results
from .reports import strict_json
from .run import compare

__all__ = ['compare', 'fill_method_list', 'listed_specs', 'record_results', 'strict_json']
