# SPDX-License-Identifier: GPL-3.0-or-later
"""The science of Lambert Bake, in numpy alone: nothing here imports Blender.

- ``methods``: the registry of the paper's methods (and FAST_RSQRT) and their kernels.
- ``tables``: the square-root tables and their hash function.
- ``lights``: the light model every method shares.
- ``light_shapes``: soft lights' shapes: closed forms, quadratures and samples.
- ``shading``: the chunked, threaded driver that shades a geometry source.
- ``geometry``: geometry sources (world-space arrays, or meshes as Blender gives them) and
  where their rays start.
- ``rays``: the ray core that shadows, the world's light and ambient occlusion share.
- ``shadows``: each light's fraction that reaches each element.
- ``world``: the world's light and ambient occlusion.
- ``sky``: a world image's directions, blocks and importance.
- ``errors``: messages kept as templates, to translate, and the kernels' error of bad input.
- ``blending``: the bake combined with an attribute's values: blend modes and channels.
- ``vectors``: dot products on the (3, N) layout, hashes of rows, luminance weights.
- ``benchmark``: synthetic vertices and lights, and round-robin timing, for the kernel
  benchmark and the command line's ``bench``.
"""
