# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry sources for the shading driver: arrays of points and normals, chunk by chunk.

Blender hands out (N, 3) rows in object space; the kernels want world space as (3, N)
rows.  A ``MeshPieces`` source keeps the rows as they were read and moves each chunk to
world space only when it is shaded, so no array of the mesh's size is ever made beyond
the ones Blender filled; an object that moves needs a new matrix, not a new read.

Normals go through the inverse transpose of the object matrix, so that non-uniform
scale keeps them perpendicular to the surface, and come out unit length: the paper's
``INTEGRATED`` method takes the normal as unit, the way a model stores it.
"""


import numpy as np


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


def _transform_rows(linear, rows, out):
    """``out`` (3, k) = ``linear`` (3, 3) times the (k, 3) ``rows`` transposed.

    A product with the transposed rows de-interleaves them for free.  BLAS takes
    another code path for a single row, with other roundings; padding it to two rows
    keeps every element's result independent of how the elements were chunked.
    """
    if len(rows) == 1:
        padded = np.zeros((2, 3), rows.dtype)
        padded[0] = rows[0]
        out[:] = np.matmul(linear, padded.T)[:, :1]
    else:
        np.matmul(linear, rows.T, out=out)


def normalize_columns(normals, scratch):
    """Make each column of (3, k) ``normals`` unit length in place; a zero column stays zero."""
    length = np.einsum('ij,ij->j', normals, normals, out=scratch)
    np.sqrt(length, out=length)
    # Adding the smallest normal float changes no length but 0, and keeps zero normals at zero.
    np.add(length, np.finfo(normals.dtype).tiny, out=length)
    np.divide(normals, length, out=normals)


class MeshPiece:
    """One mesh as read from Blender: object-space (V, 3) positions and (E, 3) normals,
    one per element (vertex or face corner), and its object matrix.

    ``element_vertices`` maps each element to its vertex (face corners); None when the
    elements are the vertices.
    """

    def __init__(self, positions, normals, matrix, element_vertices=None):
        self.positions = np.ascontiguousarray(positions, np.float32)
        self.normals = np.ascontiguousarray(normals, np.float32)
        self.element_vertices = element_vertices
        self.size = len(self.normals)
        self.set_matrix(matrix)

    def set_matrix(self, matrix):
        matrix = np.asarray(matrix, dtype=np.float64)
        self.linear = matrix[:3, :3].astype(np.float32)
        self.translation = matrix[:3, 3].astype(np.float32).reshape(3, 1)
        self.normal_linear = normal_matrix(matrix).astype(np.float32)

    def fill(self, start, stop, positions_out, normals_out, gathered):
        """World positions and (not yet unit) normals of elements [start, stop)."""
        if self.element_vertices is None:
            rows = self.positions[start:stop]
        else:
            rows = np.take(self.positions, self.element_vertices[start:stop], axis=0,
                           out=gathered[:stop - start])
        _transform_rows(self.linear, rows, positions_out)
        np.add(positions_out, self.translation, out=positions_out)
        _transform_rows(self.normal_linear, self.normals[start:stop], normals_out)


class MeshPieces:
    """Consecutive mesh pieces seen as one array of elements, moved to world space and
    normalized a chunk at a time."""

    def __init__(self, pieces):
        self.pieces = list(pieces)
        self.offsets = np.concatenate(([0], np.cumsum([piece.size for piece in self.pieces]))).astype(np.int64)
        self.size = int(self.offsets[-1])

    def fill(self, start, stop, buffers):
        """(positions, normals) of elements [start, stop), (3, k) float32, in ``buffers``."""
        count = stop - start
        positions, normals = buffers.p[:, :count], buffers.n[:, :count]
        first = int(np.searchsorted(self.offsets, start, side='right')) - 1
        for index in range(first, len(self.pieces)):
            piece_start = self.offsets[index]
            if piece_start >= stop:
                break
            low, high = max(start, piece_start), min(stop, self.offsets[index + 1])
            if high > low:
                self.pieces[index].fill(low - piece_start, high - piece_start, positions[:, low - start:high - start],
                                        normals[:, low - start:high - start], buffers.rows)
        normalize_columns(normals, buffers.scratch[:count])
        return positions, normals


class WorldArrays:
    """Positions and normals already in world space, (3, N) each, used as they are."""

    def __init__(self, positions, normals):
        if positions.ndim != 2 or positions.shape[0] != 3 or positions.shape != normals.shape:
            raise ValueError(f"positions and normals must both be (3, N), not {positions.shape} and {normals.shape}")
        self.positions, self.normals = positions, normals
        self.size = positions.shape[1]

    def fill(self, start, stop, buffers):
        return self.positions[:, start:stop], self.normals[:, start:stop]
