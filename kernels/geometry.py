# SPDX-License-Identifier: GPL-3.0-or-later
"""Object space to world space, from Blender's (N, 3) rows to the kernels' (3, N) rows.

Normals go through the inverse transpose of the object matrix, so that non-uniform
scale keeps them perpendicular to the surface, and come out unit length: the paper's
``INTEGRATED`` method takes the normal as unit, the way a model stores it.
"""

import numpy as np

from .shading import DEFAULT_CHUNK_SIZE


def normal_matrix(matrix):
    """The inverse transpose of the 3 x 3 part, up to a positive factor.

    It is the cofactor matrix times the sign of the determinant, which stays defined
    when the object is flattened to a plane (determinant 0) and keeps a mirrored
    object's normals pointing outwards.
    """
    linear = np.asarray(matrix, dtype=np.float64)[:3, :3]
    x, y, z = linear[:, 0], linear[:, 1], linear[:, 2]
    cofactor = np.column_stack((np.cross(y, z), np.cross(z, x), np.cross(x, y)))
    return cofactor * (-1.0 if np.linalg.det(linear) < 0.0 else 1.0)


def to_world(positions, normals, matrix, chunk_size=DEFAULT_CHUNK_SIZE):
    """World positions and unit world normals, each (3, N) float32, from (N, 3) rows.

    ``positions`` and ``normals`` may have different lengths (corner normals against
    vertex positions are gathered before this is called).  A zero normal stays zero.
    """
    matrix = np.asarray(matrix, dtype=np.float64)
    linear = matrix[:3, :3].astype(np.float32)
    translation = matrix[:3, 3].astype(np.float32).reshape(3, 1)
    world_positions = np.empty((3, len(positions)), np.float32)
    for start in range(0, len(positions), chunk_size):
        block = world_positions[:, start:start + chunk_size]
        np.matmul(linear, positions[start:start + chunk_size].T, out=block)
        block += translation
    world_normals = np.empty((3, len(normals)), np.float32)
    transform = normal_matrix(matrix).astype(np.float32)
    length = np.empty(min(chunk_size, len(normals)), np.float32)
    for start in range(0, len(normals), chunk_size):
        block = world_normals[:, start:start + chunk_size]
        np.matmul(transform, normals[start:start + chunk_size].T, out=block)
        size = length[:block.shape[1]]
        np.einsum('ij,ij->j', block, block, out=size)
        np.sqrt(size, out=size)
        # Dividing by at least the smallest normal float keeps zero normals at zero.
        np.maximum(size, np.finfo(np.float32).tiny, out=size)
        block /= size
    return world_positions, world_normals
