# SPDX-License-Identifier: GPL-3.0-or-later
"""The operator classes, their properties and their poll helpers; the engine they call lives
in the sub-packages, which define no operator.

- ``bake``: Bake.  ``compare``: Compare Methods.  ``method_list``: the comparison's method
  list (add, remove, move up and down).  ``view``: Side by Side, Remove Side by Side, Solo
  and Live Relighting.
- ``options``: the bake options as properties, and their drawing; ``settings``: the scene's
  settings (``scene.lambert_bake``); ``poll``: the operators' preconditions.
- ``baking/``: the bake engine (scene and lights, geometry cache, attributes, pipeline, live
  relighting).  ``comparison/``: the comparison engine (the run, renders, images, reports,
  figures, the side-by-side layout).

Imports run one way: ``kernels`` (numpy only) <- the engine <- the operators, the panels
and ``cli.py``.
"""
