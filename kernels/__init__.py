# SPDX-License-Identifier: GPL-3.0-or-later
"""The science of Lambert Bake, in numpy alone: nothing here imports Blender.

- ``methods``: the registry of the paper's methods (and FAST_RSQRT) and their kernels.
- ``lights``: the light model every method shares.
- ``tables``: the square-root tables and their hash function.
- ``shading``: the chunked, threaded driver that shades a geometry source.
- ``geometry``: geometry sources: world-space arrays, or meshes as Blender gives them.
"""

from .geometry import MeshPiece, MeshPieces, WorldArrays
from .lights import LIGHT_KINDS, Light
from .methods import METHODS, MethodSpec, build_kernel, get_method, ground_truth_kernel
from .shading import Shader, shade
from .tables import PAPER_TABLE_SIZES, ROUNDING_MODES, TABLE_SIZE_MAX, TABLE_SIZE_MIN

__all__ = ['MeshPiece', 'MeshPieces', 'WorldArrays', 'LIGHT_KINDS', 'Light', 'METHODS', 'MethodSpec',
           'build_kernel', 'get_method', 'ground_truth_kernel', 'Shader', 'shade', 'PAPER_TABLE_SIZES',
           'ROUNDING_MODES', 'TABLE_SIZE_MAX', 'TABLE_SIZE_MIN']
