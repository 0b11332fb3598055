# SPDX-License-Identifier: GPL-3.0-or-later
"""The science of Lambert Bake, in numpy alone: nothing here imports Blender.

- ``methods``: the registry of the paper's methods and their kernels.
- ``lights``: the light model every method shares.
- ``tables``: the square-root tables and their hash function.
- ``shading``: the chunked driver that shades N vertices with a method and lights.
- ``geometry``: object to world space for positions and normals.
"""

from .geometry import to_world
from .lights import Light, LIGHT_KINDS
from .methods import METHODS, build_kernel, get_method, ground_truth_kernel
from .shading import shade
from .tables import PAPER_TABLE_SIZES, ROUNDING_MODES, TABLE_SIZE_MAX, TABLE_SIZE_MIN

__all__ = ['to_world', 'Light', 'LIGHT_KINDS', 'METHODS', 'build_kernel', 'get_method',
           'ground_truth_kernel', 'shade', 'PAPER_TABLE_SIZES', 'ROUNDING_MODES',
           'TABLE_SIZE_MAX', 'TABLE_SIZE_MIN']
