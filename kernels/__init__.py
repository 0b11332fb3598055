# SPDX-License-Identifier: GPL-3.0-or-later
"""The science of Lambert Bake, in numpy alone: nothing here imports Blender.

- ``methods``: the registry of the paper's methods (and FAST_RSQRT) and their kernels.
- ``lights``: the light model every method shares.
- ``tables``: the square-root tables and their hash function.
- ``shading``: the chunked, threaded driver that shades a geometry source.
- ``geometry``: geometry sources: world-space arrays, or meshes as Blender gives them.
- ``vectors``: dot products on the (3, N) layout.
- ``benchmark``: synthetic vertices and lights, and round-robin timing, for the kernel
  benchmark and the command line's ``bench``.
"""
