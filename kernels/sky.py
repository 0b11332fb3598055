# SPDX-License-Identifier: GPL-3.0-or-later
"""An image world read as Cycles reads it, and where its light comes from (``Sky``: its
blocks, its unoccluded light, and directions drawn by importance).  See docs/design.md."""

import math

import numpy as np

from .vectors import LUMINANCE

IRRADIANCE_GRID = (64, 32)   # normals of the unoccluded light, across and from pole to pole
IMAGE_BLOCKS = (128, 64)     # what an image is summed over


def equirectangular(directions):
    """Cycles' equirectangular coordinates (u across, v up, in [0, 1]) of directions (3, ...)."""
    length = np.sqrt(np.einsum('i...,i...->...', directions, directions))
    z = directions[2] / np.maximum(length, np.finfo(directions.dtype).tiny)
    return (0.5 - np.arctan2(directions[1], directions[0]) / (2.0 * math.pi),
            1.0 - np.arccos(np.clip(z, -1.0, 1.0)) / math.pi)


def bilinear(pixels, x, y, wrap=False):
    """Values (3, ...) of ``pixels`` (H, W, 3) at pixel coordinates ``x`` (wrapping around)
    and ``y`` (clamped, or wrapping around with ``wrap``: a repeated texture)."""
    height, width = pixels.shape[:2]
    left, bottom = np.floor(x), np.floor(y)
    across, up = x - left, y - bottom
    columns = [left.astype(np.int64) % width, (left.astype(np.int64) + 1) % width]
    below = bottom.astype(np.int64)
    rows = [below % height, (below + 1) % height] if wrap else [np.clip(below, 0, height - 1),
                                                                 np.clip(below + 1, 0, height - 1)]
    value = 0.0
    for row, row_weight in ((rows[0], 1.0 - up), (rows[1], up)):
        for column, column_weight in ((columns[0], 1.0 - across), (columns[1], across)):
            value = value + pixels[row, column] * (row_weight * column_weight)[..., None]
    return np.moveaxis(value, -1, 0)


def look_up(pixels, u, v):
    """An image's value (3, ...) at equirectangular coordinates, bilinear between pixel centres."""
    height, width = pixels.shape[:2]
    return bilinear(pixels, u * width - 0.5, v * height - 0.5)


def directions_at(u, v):
    """Unit directions (3, len(v), len(u)) at equirectangular coordinates ``u`` across and
    ``v`` up: the inverse of ``equirectangular``."""
    phi = (0.5 - np.asarray(u, np.float64)) * 2.0 * math.pi
    theta = (1.0 - np.asarray(v, np.float64)) * math.pi
    sin_theta = np.sin(theta)[:, None]
    return np.stack([sin_theta * np.cos(phi)[None], sin_theta * np.sin(phi)[None],
                     np.broadcast_to(np.cos(theta)[:, None], (len(theta), len(phi)))])


class Sky:
    """An image world's blocks (see the module): ``turn`` (3, 3) takes world directions to the
    image's, a rotation."""

    def __init__(self, pixels, turn):
        self.turn = np.asarray(turn, np.float32)
        light, centroids, self.u_edges, v_edges = _blocks(_at_least_blocks(pixels), *IMAGE_BLOCKS)
        self.z_edges = -np.cos(v_edges * math.pi)   # v = 1 - acos(z) / pi, increasing with z
        solid_angle = 2.0 * math.pi * np.diff(self.z_edges)[:, None] * np.diff(self.u_edges)[None]
        self.width = len(self.u_edges) - 1
        self.grid = _unoccluded_grid(light, solid_angle, self.turn.T.astype(np.float64) @ centroids.reshape(3, -1))
        brightness = np.maximum(light @ LUMINANCE, 0.0)
        power = brightness * solid_angle
        self.sampled = power.sum() > 0.0   # a black image: nothing to draw from
        # 0 for a uniform image, towards 1 as its light gathers into a small sun.
        self.concentration = 1.0 - power.sum() ** 2 / (4.0 * math.pi * (brightness * power).sum()) \
            if self.sampled else 0.0
        self.share = (power / power.sum()).ravel() if self.sampled else None
        self.cumulative = np.cumsum(self.share) if self.sampled else None
        self.per_solid_angle = (self.share / solid_angle.ravel()).astype(np.float32) if self.sampled else None

    @classmethod
    def of(cls, world):
        """The world's Sky, or None for a mapping that moves, shears or stretches directions."""
        mapping = np.asarray(world.mapping, np.float64)
        gram = mapping @ mapping.T
        if np.any(world.translation) or not np.allclose(gram, np.eye(3) * gram[0, 0], atol=1e-6 * gram[0, 0]):
            return None
        return cls(world.pixels, mapping / math.sqrt(gram[0, 0]))

    def unoccluded(self, normals):
        """The light (3, k) that normals (3, k) would get with nothing in the way."""
        width, height = IRRADIANCE_GRID
        u, v = equirectangular(normals)
        return bilinear(self.grid, u * width, v * (height - 1))

    def density(self, directions):
        """The sampling density (per steradian) at world directions (3, ...)."""
        turned = np.einsum('ij,j...->i...', self.turn, directions)
        u, v = equirectangular(turned)
        column = np.clip(np.searchsorted(self.u_edges, u, 'right') - 1, 0, self.width - 1)
        z = -np.cos(v * math.pi)
        row = np.clip(np.searchsorted(self.z_edges, z, 'right') - 1, 0, len(self.z_edges) - 2)
        return self.per_solid_angle[row * self.width + column]

    def sample(self, first, second):
        """World directions (3, ...) drawn from the blocks by two numbers in [0, 1) each: the
        first picks a block by its share and places the direction across it, the second up it
        (uniform in solid angle): strata of the numbers stay strata of directions."""
        index = np.minimum(np.searchsorted(self.cumulative, first, 'right'), len(self.share) - 1)
        across = np.clip((first - (self.cumulative[index] - self.share[index])) / self.share[index], 0.0, 1.0)
        row, column = np.divmod(index, self.width)
        u = self.u_edges[column] + across * (self.u_edges[column + 1] - self.u_edges[column])
        z = self.z_edges[row] + second * (self.z_edges[row + 1] - self.z_edges[row])
        phi = (0.5 - u) * 2.0 * math.pi
        sin_theta = np.sqrt(np.maximum(1.0 - z * z, 0.0))
        turned = np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), z]).astype(np.float32)
        return np.einsum('ji,j...->i...', self.turn, turned)


def _unoccluded_grid(light, solid_angle, directions):
    """The unoccluded light at the grid's normals (H, W, 3): the blocks' light at their
    centroids (3, B), weighed by solid angle and cosine, over the same sum for a uniform
    image, so that a uniform image gives exactly its value."""
    directions = (directions / np.linalg.norm(directions, axis=0)).astype(np.float32)
    light = light.reshape(-1, 3).astype(np.float32)
    solid_angle = solid_angle.reshape(1, -1).astype(np.float32)
    width, height = IRRADIANCE_GRID
    normals = directions_at(np.arange(width) / width, np.arange(height) / (height - 1)).reshape(3, -1)
    values = np.empty((normals.shape[1], 3), np.float32)
    for first in range(0, normals.shape[1], width):   # a row of normals at a time: bounded memory
        cosines = np.maximum(normals[:, first:first + width].T.astype(np.float32) @ directions, 0.0) * solid_angle
        values[first:first + width] = (cosines @ light) / cosines.sum(axis=1, keepdims=True)
    return values.reshape(height, width, 3)


def _at_least_blocks(pixels):
    """A small image resampled as Cycles reads it (bilinear) onto twice the blocks' grid, so
    that the blocks hold what the rays see; a large one as it is."""
    width, height = 2 * IMAGE_BLOCKS[0], 2 * IMAGE_BLOCKS[1]
    if pixels.shape[0] >= height and pixels.shape[1] >= width:
        return pixels
    u, v = np.meshgrid((np.arange(width) + 0.5) / width, (np.arange(height) + 0.5) / height)
    return np.moveaxis(look_up(pixels, u, v), 0, -1).astype(np.float32)


def _blocks(pixels, width, height):
    """An image (H, W, 3) summed over at most ``width`` x ``height`` blocks: each block's mean
    light (h, w, 3), its light's centroid direction (3, h, w), and the blocks' edges in u
    (w + 1,) and v (h + 1,)."""
    rows, columns = pixels.shape[:2]
    row_starts = np.unique(np.arange(min(height, rows)) * rows // min(height, rows))
    column_starts = np.unique(np.arange(min(width, columns)) * columns // min(width, columns))
    directions = directions_at((np.arange(columns) + 0.5) / columns, (np.arange(rows) + 0.5) / rows)
    pixel_angle = np.sqrt(1.0 - directions[2, :, 0] ** 2)   # in proportion to each row's solid angle

    def summed(values):   # (..., H, W) over the blocks
        return np.add.reduceat(np.add.reduceat(values, row_starts, axis=-2), column_starts, axis=-1)
    light = np.moveaxis(pixels, -1, 0).astype(np.float64) * pixel_angle[:, None]
    weight = light.sum(axis=0) + 1e-6 * pixel_angle[:, None]   # a black block: its centre
    centroids = summed(directions * weight)
    mean_light = summed(light) / summed(np.broadcast_to(pixel_angle[:, None], (rows, columns)))
    return (np.moveaxis(mean_light, 0, -1), centroids / np.linalg.norm(centroids, axis=0),
            np.append(column_starts, columns) / columns, np.append(row_starts, rows) / rows)
