# SPDX-License-Identifier: GPL-3.0-or-later
"""Object space to world space (numpy only)."""

import numpy as np
import pytest

from lambert_bake.kernels.geometry import normal_matrix, to_world, transform_normals, transform_positions


def ellipsoid_points(count=2000, seed=3):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(count, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v.astype(np.float32)


def test_non_uniform_scale_keeps_normals_perpendicular():
    """A unit sphere scaled to an ellipsoid: world normals are the ellipsoid's gradient."""
    points = ellipsoid_points()
    scale = np.array([3.0, 1.0, 0.25])
    matrix = np.diag([*scale, 1.0])
    matrix[:3, 3] = (1.0, 2.0, 3.0)
    positions = transform_positions(points, matrix, np.empty((3, len(points)), np.float32), chunk_size=333)
    normals = transform_normals(points, matrix, np.empty((3, len(points)), np.float32), chunk_size=333)
    world = points * scale + (1.0, 2.0, 3.0)
    np.testing.assert_allclose(positions.T, world, atol=1e-6)
    gradient = (world - (1.0, 2.0, 3.0)) / scale ** 2
    gradient /= np.linalg.norm(gradient, axis=1)[:, None]
    np.testing.assert_allclose(normals.T, gradient, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=0), 1.0, atol=1e-6)


def test_rotation_and_mirror():
    angle = 0.7
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    mirror = np.diag([-1.0, 1.0, 1.0])
    matrix = np.eye(4)
    matrix[:3, :3] = rotation @ mirror
    points = ellipsoid_points(100)
    positions, normals = to_world(points, points, matrix)
    # On a mirrored sphere the outward normal is still the position.
    np.testing.assert_allclose(normals, positions, atol=1e-6)


def test_flattened_object_and_zero_normals():
    matrix = np.diag([1.0, 1.0, 0.0, 1.0])
    assert np.all(np.isfinite(normal_matrix(matrix)))
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], np.float32)
    _, world = to_world(normals, normals, matrix)
    np.testing.assert_allclose(world.T, [[0, 0, 1], [0, 0, 0], [0, 0, 0]], atol=1e-7)
    assert np.all(np.isfinite(world))


def test_positions_and_normals_may_differ_in_count():
    positions, normals = to_world(np.zeros((2, 3), np.float32), np.ones((5, 3), np.float32), np.eye(4))
    assert positions.shape == (3, 2) and normals.shape == (3, 5)
    np.testing.assert_allclose(normals, 1 / np.sqrt(3), rtol=1e-6)


@pytest.mark.parametrize('count', [0, 1])
def test_tiny_meshes(count):
    positions, normals = to_world(np.ones((count, 3), np.float32), np.ones((count, 3), np.float32), np.eye(4))
    assert positions.shape == (3, count)
