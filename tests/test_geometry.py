# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry sources: meshes as Blender gives them, moved to world space chunk by chunk (numpy only)."""

import numpy as np
import pytest

from lambert_bake.kernels.geometry import MeshPiece, MeshPieces, normal_matrix
from lambert_bake.kernels.shading import Workspace, world_arrays


def framed(source, chunk_size=4096):
    """The whole source in its frame, gathered chunk by chunk as the shading driver does."""
    positions = np.empty((3, source.size), np.float32)
    normals = np.empty((3, source.size), np.float32)
    workspace = Workspace(max(1, min(chunk_size, source.size)), np.float32)
    for start in range(0, source.size, chunk_size):
        stop = min(start + chunk_size, source.size)
        p, n = source.fill(start, stop, workspace.fill_buffers(stop - start))
        positions[:, start:stop], normals[:, start:stop] = p, n
    return positions, normals


def world(source, chunk_size=4096):
    """The source's positions back in world space (float64), and its normals."""
    positions, normals = framed(source, chunk_size)
    return unframed(positions, source.frame), normals


def unframed(positions, frame):
    return positions.astype(np.float64) / frame.scale + np.asarray(frame.origin)[:, None]


def sphere_points(count=2000, seed=3):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(count, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v.astype(np.float32)


def test_non_uniform_scale_keeps_normals_perpendicular():
    """A unit sphere scaled to an ellipsoid: world normals are the ellipsoid's gradient."""
    points = sphere_points()
    scale = np.array([3.0, 1.0, 0.25])
    matrix = np.diag([*scale, 1.0])
    matrix[:3, 3] = (1.0, 2.0, 3.0)
    positions, normals = world(MeshPieces([MeshPiece(points, points, matrix)]), chunk_size=333)
    expected = points * scale + (1.0, 2.0, 3.0)
    np.testing.assert_allclose(positions.T, expected, atol=1e-6)
    gradient = (expected - (1.0, 2.0, 3.0)) / scale ** 2
    gradient /= np.linalg.norm(gradient, axis=1)[:, None]
    np.testing.assert_allclose(normals.T, gradient, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=0), 1.0, atol=1e-6)


def test_rotation_and_mirror():
    angle = 0.7
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    matrix = np.eye(4)
    matrix[:3, :3] = rotation @ np.diag([-1.0, 1.0, 1.0])
    points = sphere_points(100)
    positions, normals = world(MeshPieces([MeshPiece(points, points, matrix)]))
    # On a mirrored sphere the outward normal is still the position.
    np.testing.assert_allclose(normals, positions, atol=1e-6)


def test_flattened_object_and_zero_normals():
    matrix = np.diag([1.0, 1.0, 0.0, 1.0])
    assert np.all(np.isfinite(normal_matrix(matrix)))
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], np.float32)
    _, unit = world(MeshPieces([MeshPiece(normals, normals, matrix)]))
    np.testing.assert_allclose(unit.T, [[0, 0, 1], [0, 0, 0], [0, 0, 0]], atol=1e-7)


def test_face_corners_gather_their_vertices():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], np.float32)
    corners = np.array([0, 1, 2, 2, 1, 3, 3], np.intp)
    normals = np.tile(np.float32([0, 0, 2]), (len(corners), 1))
    matrix = np.eye(4)
    matrix[:3, 3] = (10.0, 0.0, 0.0)
    world_positions, world_normals = world(MeshPieces([MeshPiece(positions, normals, matrix, corners)]), 3)
    np.testing.assert_array_equal(world_positions.T, positions[corners] + (10, 0, 0))
    np.testing.assert_array_equal(world_normals.T, np.tile([0, 0, 1], (7, 1)))


def test_pieces_are_chunked_without_changing_a_bit():
    """Several meshes with their own matrices; chunk boundaries anywhere, one-element slices too."""
    rng = np.random.default_rng(11)
    pieces = []
    for count in (1, 2, 5, 300, 1, 1000, 7):
        matrix = np.eye(4)
        matrix[:3, :3] = rng.normal(size=(3, 3))
        matrix[:3, 3] = rng.normal(size=3) * 10
        points = rng.normal(size=(count, 3)).astype(np.float32)
        pieces.append(MeshPiece(points, sphere_points(count, seed=count), matrix))
    source = MeshPieces(pieces)
    reference = framed(source, chunk_size=source.size)
    for chunk_size in (1, 2, 3, 64, 301, 999):
        for got, expected in zip(framed(source, chunk_size), reference):
            np.testing.assert_array_equal(got, expected)
    expected_positions = np.concatenate([p.positions @ p.matrix[:3, :3].T + p.matrix[:3, 3] for p in pieces])
    np.testing.assert_allclose(unframed(reference[0], source.frame).T, expected_positions, rtol=1e-5, atol=1e-4)


def test_moving_a_piece_needs_no_new_arrays():
    points = sphere_points(50)
    piece = MeshPiece(points, points, np.eye(4))
    moved = np.eye(4)
    moved[:3, 3] = (0.0, 0.0, 7.0)
    piece.set_matrix(moved)
    positions, _ = world(MeshPieces([piece]))
    np.testing.assert_allclose(positions.T, points + (0, 0, 7), atol=1e-6)


@pytest.mark.parametrize('count', [0, 1])
def test_tiny_meshes(count):
    piece = MeshPiece(np.ones((count, 3), np.float32), np.ones((count, 3), np.float32), np.eye(4))
    source = MeshPieces([piece])
    assert source.size == count
    if count:
        _, normals = world(source)
        np.testing.assert_allclose(normals, 1 / np.sqrt(3), rtol=1e-6)


def test_world_arrays_moves_every_chunk_once():
    """The comparison's geometry: the whole source in world space, against float64 products."""
    rng = np.random.default_rng(5)
    pieces, expected_positions, expected_normals = [], [], []
    for count in (3, 1, 700, 41):
        matrix = np.eye(4)
        matrix[:3, :3] = rng.normal(size=(3, 3))
        matrix[:3, 3] = rng.normal(size=3) * 5
        points = rng.normal(size=(count, 3)).astype(np.float32)
        normals = sphere_points(count, seed=count + 1)
        pieces.append(MeshPiece(points, normals, matrix))
        expected_positions.append(points.astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3])
        world_normals = normals.astype(np.float64) @ np.linalg.inv(matrix[:3, :3])
        expected_normals.append(world_normals / np.linalg.norm(world_normals, axis=1)[:, None])
    for chunk_size in (1, 64, 10_000):
        arrays = world_arrays(MeshPieces(pieces), chunk_size)
        assert arrays.positions.shape == arrays.normals.shape == (3, 745)
        np.testing.assert_allclose(unframed(arrays.positions, arrays.frame).T, np.concatenate(expected_positions),
                                   rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(arrays.normals.T, np.concatenate(expected_normals), atol=2e-5)
        again = arrays.fill(10, 20, None)
        np.testing.assert_array_equal(again[0], arrays.positions[:, 10:20])
