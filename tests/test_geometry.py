# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry sources: meshes as Blender gives them, moved to world space chunk by chunk (numpy only)."""

import numpy as np
import pytest

from lambert_bake.kernels.geometry import (MeshPiece, MeshPieces, corner_groups, corner_inwards, normal_matrix,
                                           ray_start_directions, start_direction_steps, vertex_inwards, vertex_means)
from lambert_bake.kernels.shading import Workspace, world_arrays
from lambert_bake.kernels.rays import finished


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


def quad_grid(count):
    """A flat ``count`` x ``count`` grid of unit quads at z 0: its positions, corner vertices, face sizes."""
    x, y = np.meshgrid(np.arange(count + 1.0), np.arange(count + 1.0), indexing='ij')
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1).astype(np.float32)
    i, j = np.meshgrid(np.arange(count), np.arange(count), indexing='ij')
    first = (i * (count + 1) + j).ravel()
    corners = np.stack([first, first + count + 1, first + count + 2, first + 1], axis=1).ravel().astype(np.int32)
    return positions, corners, np.full(count * count, 4, np.int32)


def face_edges(corners, sizes):
    """The edges (L, 2) of faces of 4 corners, each once."""
    quads = corners.reshape(-1, 4)
    pairs = np.sort(np.stack([quads, np.roll(quads, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    return np.unique(pairs, axis=0).astype(np.int32)


@pytest.mark.parametrize('chunk', [1, 5, 1 << 20])
def test_a_vertex_way_into_its_faces_is_zero_inside_and_inwards_at_borders(chunk):
    positions, corners, sizes = quad_grid(2)   # vertices (x, y) for x, y in 0, 1, 2: number 3x + y
    inwards = vertex_inwards(positions, face_edges(corners, sizes), chunk)
    expected = {4: (0.0, 0.0, 0.0),    # the middle: its four edges cancel
                0: (1.0, 1.0, 0.0),    # a corner: along both its edges
                1: (1.0, 0.0, 0.0),    # (0, 1), a border's middle: away from it
                5: (0.0, -1.0, 0.0)}   # (1, 2)
    for vertex, way in expected.items():
        np.testing.assert_allclose(inwards[vertex], way, atol=1e-6)


def test_where_a_wall_stands_on_a_floor_the_way_points_into_the_room():
    """A floor (z 0, x from 0) and a wall (x 0) sharing the edge's vertices: at the seam's
    middle vertex, the way is into both (up and along the floor); a face corner's, into its
    own face (a floor corner's along the floor, a wall corner's up the wall), so that each
    starts in front of the other surface."""
    positions, corners, sizes = quad_grid(2)
    seam = positions[:, 0] == 0.0   # the wall: the floor turned up about its edge x 0
    wall = np.stack([np.zeros(len(positions)), positions[:, 1], positions[:, 0]], axis=1)[~seam]
    index = np.where(seam, np.arange(len(positions)), len(positions) + np.cumsum(~seam) - 1)
    all_positions = np.concatenate([positions, wall]).astype(np.float32)
    all_corners = np.concatenate([corners, index[corners.reshape(-1, 4)[:, ::-1].ravel()]]).astype(np.int32)
    all_sizes = np.concatenate([sizes, sizes])
    way = vertex_inwards(all_positions, face_edges(all_corners, all_sizes))[1]   # (0, 1, 0): the seam's middle
    np.testing.assert_allclose(way / np.linalg.norm(way), (np.sqrt(0.5), 0.0, np.sqrt(0.5)), atol=1e-6)
    normals = np.repeat(np.array([(0.0, 0.0, 1.0), (1.0, 0.0, 0.0)], np.float32), len(corners), axis=0)
    directions = corner_inwards(all_positions, all_corners, all_sizes, normals)
    middle = all_corners == 1
    np.testing.assert_allclose(directions[middle & (normals[:, 2] == 1.0)], [(2 * np.sqrt(0.5), 0.0, 0.0)] * 2, atol=1e-6)
    np.testing.assert_allclose(directions[middle & (normals[:, 0] == 1.0)], [(0.0, 0.0, 2 * np.sqrt(0.5))] * 2, atol=1e-6)


@pytest.mark.parametrize('corners', [False, True])
def test_the_start_directions_of_pieces_found_together_are_each_pieces_own(corners):
    """Small pieces' start directions are found in one pass (``start_direction_steps``): the same as each alone."""
    pieces, topologies, alone = [], [], []
    for count, lift in ((2, 0.0), (3, 1.0), (1, 2.0)):
        positions, faces, sizes = quad_grid(count)
        positions[:, 2] = lift * positions[:, 0] ** 2   # curved: directions that differ per piece
        normals = np.tile(np.float32([0.0, 0.0, 1.0]), (len(faces) if corners else len(positions), 1))
        piece = MeshPiece(positions, normals, np.eye(4), faces if corners else None)
        topology = sizes if corners else face_edges(faces, sizes)
        pieces.append(piece)
        topologies.append(topology)
        alone.append(ray_start_directions(positions, piece.normals, (faces, sizes) if corners else topology, corners))
    finished(start_direction_steps(pieces, topologies, batch=41 if corners else 26))   # two pieces together, one alone
    for piece, expected in zip(pieces, alone):
        np.testing.assert_allclose(piece.start_directions, expected, atol=1e-6)
    assert not np.allclose(alone[1][:len(alone[0])], alone[0][:len(alone[1])])


def test_a_vertex_bakes_as_the_mean_of_its_corners_groups():
    """Corner groups: one element per vertex and corner normal and face, shares of a vertex
    summing to 1, and a vertex's value the mean of its corners' (a loose vertex its own)."""
    vertex_normals = np.array([[0, 0, 1], [0, 0, 1], [0, 1, 0]], np.float32)
    corner_vertices = np.array([0, 0, 0, 1, 1], np.int32)   # vertex 2 is loose
    up, side = [0, 0, 1], [1, 0, 0]
    corner_normals = np.array([up, side, side, up, up], np.float32)
    faces = np.array([up, side, side, up, side], np.float32)   # vertex 1's second corner leans
    vertices, normals, group_faces, groups = corner_groups(vertex_normals, corner_vertices, corner_normals, faces)
    assert vertices.tolist() == [0, 0, 1, 1, 2]
    np.testing.assert_array_equal(normals, [up, side, up, up, [0, 1, 0]])
    np.testing.assert_array_equal(group_faces, [up, side, up, side, [0, 1, 0]])
    np.testing.assert_allclose(groups.shares, [1 / 3, 2 / 3, 0.5, 0.5, 1.0])
    rows = np.array([[3.0, 1.0], [6.0, 1.0], [2.0, 1.0], [4.0, 1.0], [7.0, 1.0]], np.float32)
    np.testing.assert_allclose(vertex_means(rows, vertices, groups.shares, 3), [[5.0, 1.0], [3.0, 1.0], [7.0, 1.0]])
    # Every corner its vertex's normal and face: the vertices are the elements.
    assert corner_groups(vertex_normals, corner_vertices, np.array([up] * 5, np.float32),
                         np.array([up] * 5, np.float32)) is None
