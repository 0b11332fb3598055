# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounced light's nodes in numpy alone: a hit triangle's lattice, cut by the rays that find
it, interpolates a light linear across it exactly, is cut finer where its light disagrees,
and its corners are shared."""

import numpy as np
import pytest

from lambert_bake.kernels import bounce


def surfaces(triangles):
    corners = np.asarray(triangles, np.float32)
    count = len(corners)
    normals = np.tile(np.array([0.0, 0.0, 1.0], np.float32), (count, 3, 1))
    return bounce.CasterSurfaces(corners, normals, np.ones((count, 3, 3), np.float32), np.full(count, -1, np.int32),
                                 np.zeros((count, 3, 2), np.float32), np.zeros((count, 3), np.float32),
                                 np.zeros(count, bool))


def rays_hitting(face, count):
    return bounce.KeptRays(0, 1, np.full((count, 1), face, np.int32), np.zeros((2, count, 1), np.float16),
                           slice(None))


@pytest.mark.parametrize('hits, cuts', [(10, 1), (16 * 9, 3), (16 * 49, 7), (10 ** 6, bounce.MOST_CUTS)])
def test_a_hit_triangle_is_cut_by_its_rays_and_interpolates_a_linear_light_exactly(hits, cuts):
    nodes = bounce.Nodes(surfaces([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]))
    new = nodes.add([rays_hitting(0, hits)], bounce.HITS_PER_CELL)
    assert nodes.cuts[0] == cuts and len(new) == (cuts + 1) * (cuts + 2) // 2 == nodes.size
    source = nodes.source(new, None)
    light = (1.0 + 2.0 * source.positions[0] + 3.0 * source.positions[1]).astype(np.float64)
    rng = np.random.default_rng(1)
    weights = rng.random((2000, 2))
    weights = np.where(weights.sum(axis=1, keepdims=True) > 1.0, 1.0 - weights, weights)
    barycentric = np.column_stack([1.0 - weights.sum(axis=1), weights]).astype(np.float32)
    cell, shares = nodes.cell(np.zeros(2000, np.int32), barycentric)
    assert (shares > -1e-6).all() and np.allclose(shares.sum(axis=1), 1.0, atol=1e-6)
    points = barycentric.astype(np.float64) @ np.array([[0, 0], [1, 0], [0, 1]], np.float64)
    assert np.allclose((shares * light[cell]).sum(axis=1), 1.0 + 2.0 * points[:, 0] + 3.0 * points[:, 1], atol=1e-5)


def test_triangles_share_the_nodes_of_their_corners_on_one_side_and_not_across_sides():
    square = surfaces([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]])
    nodes = bounce.Nodes(square)
    nodes.add([rays_hitting(0, 1), rays_hitting(1, 1)])
    assert nodes.size == 4   # the square's corners
    nodes.add([rays_hitting(-(0 + 2), 1)])   # the first triangle's back
    assert nodes.size == 7
    backs = nodes.source(np.arange(4, 7), None)
    assert np.allclose(backs.normals, [[0], [0], [-1]])


def test_a_lattice_is_cut_finer_only_where_its_light_disagrees():
    pair = surfaces([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[2, 0, 0], [3, 0, 0], [2, 1, 0]]])
    nodes = bounce.Nodes(pair)
    first = nodes.add([rays_hitting(0, 16 * 49), rays_hitting(1, 16 * 49)])
    coarse = int(np.ceil(np.sqrt(16 * 49 / bounce.COARSE_HITS)))
    assert list(nodes.cuts[[0, 2]]) == [coarse, coarse] and len(first) == 2 * (coarse + 1) * (coarse + 2) // 2
    positions = nodes.source(first, None).positions
    light = np.where(positions[0] < 0.5, 1.0, 0.1)[:, None].repeat(3, axis=1)   # a shadow's edge on the first
    light[positions[0] >= 2.0] = 1.0 + 0.1 * positions[1][positions[0] >= 2.0, None]   # the second: nearly even
    finer = nodes.refine(light.astype(np.float32))
    assert list(nodes.cuts[[0, 2]]) == [7, coarse]
    assert len(finer) == (7 + 1) * (7 + 2) // 2 - 3   # its corners shared with the coarse lattice's
    assert nodes.in_use(first).sum() == len(first) - ((coarse + 1) * (coarse + 2) // 2 - 3)
    assert nodes.in_use(finer).all()


def test_carried_rays_bring_the_mean_of_albedo_times_the_interpolated_light_whatever_its_colours():
    square = surfaces([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]])
    square.albedo[:] = [0.2, 0.5, 0.9]
    rng = np.random.default_rng(4)
    samples, elements = 40, 3
    faces = rng.choice([0, 1, bounce.MISSED], (samples, elements)).astype(np.int32)
    weights = (rng.random((2, samples, elements)) * 0.5).astype(np.float16)
    rays = bounce.KeptRays(0, elements, faces, weights, slice(None))
    nodes = bounce.Nodes(square)
    nodes.add([rays], bounce.HITS_PER_CELL)
    carried = [bounce.CarriedRays.of(rays, nodes)]
    colour = np.array([1.0, 0.6, 0.3])
    one_colour = lambda at: (0.5 + at[0]) * colour   # a light's own term: linear, so interpolated exactly
    two_colours = lambda at: one_colour(at) + np.array([at[1], 0.0, 0.2 * at[1]])
    positions = nodes.source(np.arange(nodes.size), None).positions.T.astype(np.float64)
    for light_at, one in ((one_colour, True), (two_colours, False)):
        light = np.array([light_at(at) for at in positions], np.float32)
        assert (bounce._channels(light)[0] is not None) == one
        expected = np.zeros((3, elements))
        for (sample, element), face in np.ndenumerate(faces):
            if face != bounce.MISSED:
                second, third = weights[:, sample, element].astype(np.float64)
                at = np.array([1.0 - second - third, second, third]) @ square.corners[face].astype(np.float64)
                expected[:, element] += square.albedo[face, 0] * light_at(at) / samples
        assert np.allclose(bounce.bounced(carried, light, elements), expected, rtol=2e-3, atol=1e-5)
        # A light of negative power bounces its negative light, one colour still.
        assert (bounce._channels(-light)[0] is not None) == one
        assert np.allclose(bounce.bounced(carried, -light, elements), -expected, rtol=2e-3, atol=1e-5)


def test_the_albedo_at_a_hit_is_its_corners_colours_interpolated():
    triangle = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    albedo = np.array([[[0.2, 0.4, 0.6]] * 3, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.5]]], np.float32)
    plain = surfaces([triangle, triangle])
    painted = bounce.CasterSurfaces(plain.corners, plain.normals, albedo, plain.textures, plain.uvs, plain.emission,
                                    plain.closed)
    rng = np.random.default_rng(5)
    faces = rng.integers(0, 2, 50)
    weights = rng.dirichlet([1.0, 1.0, 1.0], 50).astype(np.float32)
    expected = np.einsum('nc,nci->ni', weights.astype(np.float64), albedo[faces].astype(np.float64))
    assert np.allclose(painted.albedo_at(faces, weights), expected, atol=1e-6)


def test_rays_that_hit_nothing_bring_no_light():
    square = surfaces([[[0, 0, 0], [1, 0, 0], [1, 1, 0]]])
    rays = bounce.KeptRays(0, 2, np.full((8, 2), bounce.MISSED, np.int32), np.zeros((2, 8, 2), np.float16),
                           slice(None))
    nodes = bounce.Nodes(square)
    assert not len(nodes.add([rays]))
    gather = bounce.Gather(square, 1, [[rays]], [2], nodes, np.zeros(0, np.int64), [], np.zeros((0, 3), np.float32))
    (light,) = gather.light(gather.direct, keep=True)
    assert light.shape == (3, 2) and not light.any()


def test_forgotten_rays_miss_and_the_albedo_at_the_others_hits_stays_theirs():
    """A node whose lattice was cut again keeps its rays as missed; the albedo kept at the
    other rays' hits (where images colour the casters) stays in their order."""
    rng = np.random.default_rng(3)
    faces = rng.integers(-1, 4, (6, 4)).astype(np.int32)   # some missed (-1)
    albedo = rng.random(((faces != bounce.MISSED).sum(), 3)).astype(np.float16)
    columns = np.array([0, 1, 1, 2, 3])   # elements 1 and 2 share a column
    rays = bounce.KeptRays(10, 15, faces.copy(), np.zeros((2, 6, 4), np.float16), columns, albedo.copy())
    by_hit = {(sample, column): albedo[number] for number, (sample, column) in enumerate(zip(*np.nonzero(
        faces != bounce.MISSED)))}
    second = bounce.KeptRays(15, 17, faces[:, :2].copy(), np.zeros((2, 6, 2), np.float16), slice(None))
    first, after = bounce._forget([rays, second], np.array([True, True, False, False, True, False, True]))
    expected = faces.copy()
    expected[:, [0, 3]] = bounce.MISSED   # column 1 stays: element 2 shares it
    assert np.array_equal(first.faces, expected)
    kept_hits = list(zip(*np.nonzero(expected != bounce.MISSED)))
    assert np.array_equal(first.albedo, np.array([by_hit[hit] for hit in kept_hits]))
    assert np.array_equal(after.faces[:, 0], faces[:, 0]) and (after.faces[:, 1] == bounce.MISSED).all()
