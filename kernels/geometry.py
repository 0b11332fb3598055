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
    x, y, z = linear.T.tolist()
    # Scalar crosses: np.cross costs tens of microseconds a call, per object.
    columns = (_cross(y, z), _cross(z, x), _cross(x, y))
    sign = -1.0 if sum(a * b for a, b in zip(x, columns[0])) < 0.0 else 1.0
    return np.array(columns).T * sign


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def transform_positions(local, matrix, out, chunk_size=DEFAULT_CHUNK_SIZE):
    """``out`` (3, N) = the (N, 3) rows ``local`` moved to world space by a 4 x 4 matrix."""
    matrix = np.asarray(matrix, dtype=np.float64)
    linear = matrix[:3, :3].astype(np.float32)
    translation = matrix[:3, 3].astype(np.float32).reshape(3, 1)
    for start in range(0, len(local), chunk_size):
        block = out[:, start:start + chunk_size]
        # A matrix product with the transposed rows de-interleaves them for free.
        np.matmul(linear, local[start:start + chunk_size].T, out=block)
        block += translation
    return out


def transform_normals(local, matrix, out, chunk_size=DEFAULT_CHUNK_SIZE):
    """``out`` (3, N) = unit world normals of the (N, 3) rows ``local``; zero stays zero."""
    transform = normal_matrix(matrix).astype(np.float32)
    length = np.empty(min(chunk_size, len(local)), np.float32)
    for start in range(0, len(local), chunk_size):
        block = out[:, start:start + chunk_size]
        np.matmul(transform, local[start:start + chunk_size].T, out=block)
        size = length[:block.shape[1]]
        np.einsum('ij,ij->j', block, block, out=size)
        np.sqrt(size, out=size)
        # Dividing by at least the smallest normal float keeps zero normals at zero.
        np.maximum(size, np.finfo(np.float32).tiny, out=size)
        block /= size
    return out


def to_world(positions, normals, matrix):
    """World positions and unit world normals, each (3, N) float32, from (N, 3) rows."""
    return (transform_positions(positions, matrix, np.empty((3, len(positions)), np.float32)),
            transform_normals(normals, matrix, np.empty((3, len(normals)), np.float32)))
