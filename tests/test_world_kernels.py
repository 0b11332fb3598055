# SPDX-License-Identifier: GPL-3.0-or-later
"""The world kernels without Blender: a floor under a roof that ends (the half-plane z = 1,
x < 0) lit by a uniform world, against the closed form of the sky it sees; an image world
against float64 quadratures; ambient occlusion within a distance; the sampled directions."""

import math

import numpy as np
import pytest

from lambert_bake.kernels.adaptive import FIRST_SHARE
from lambert_bake.kernels.geometry import IDENTITY, MeshPiece, MeshPieces, WorldArrays
from lambert_bake.kernels.lights import Light
from lambert_bake.kernels.light_shapes import unit_square_points
from lambert_bake.kernels.rays import Occlusion
from lambert_bake.kernels.shadows import light_factors
from lambert_bake.kernels.sky import Sky
from lambert_bake.kernels.world import World, ambient_occlusion, cosine_directions, world_term
from procedural_sky import sky_image
from test_shadow_kernels import WALL_HEIGHT, HalfPlane

FLOOR_X = np.linspace(-3.0, 3.0, 61)


def floor(x=FLOOR_X):
    """Floor points at ``x`` (y 0, z 0), facing up, and one with a zero normal."""
    positions = np.zeros((3, len(x) + 1), np.float32)
    positions[0, :-1] = x
    normals = np.zeros((3, len(x) + 1), np.float32)
    normals[2, :-1] = 1.0
    return WorldArrays(positions, normals)


def sky_seen(x):
    """The share of a floor point's cosine-weighted sky that the roof leaves: projected onto
    the unit disk (where the cosine weighting is uniform), the roof hides the part of the
    half-disk beyond an ellipse of semi-axes |x| / sqrt(1 + x^2) and 1."""
    return 0.5 * (1.0 + x / np.sqrt(WALL_HEIGHT ** 2 + x * x))


def under_roof(x):
    """V(d) for a floor point at ``x``: 0 for a ray that meets the roof."""
    return lambda d: ~((x + d[0] / np.maximum(d[2], 1e-12) < 0.0) & (d[2] > 0.0))


def roof():
    """The roof as a caster that reaches far: grazing rays hit it too."""
    return Occlusion(HalfPlane().cast, 1e6)


def quadrature(world, normal, visible=lambda directions: 1.0, steps=800):
    """(1 / pi) * integral of L(d) V(d) max(n . d, 0) dd, float64, on a dense grid uniform in
    solid angle (cos theta, phi) about the normal: independent of the sampler."""
    cos_t = (np.arange(steps) + 0.5) / steps
    phi = (np.arange(2 * steps) + 0.5) / (2 * steps) * 2.0 * math.pi
    c, p = np.meshgrid(cos_t, phi, indexing='ij')
    s = np.sqrt(1.0 - c * c)
    normal = np.asarray(normal, np.float64) / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    first = np.cross(normal, helper)
    first /= np.linalg.norm(first)
    second = np.cross(normal, first)
    directions = (s * np.cos(p))[None] * first[:, None, None] + (s * np.sin(p))[None] * second[:, None, None] \
        + c[None] * normal[:, None, None]
    light = world.radiance(directions.reshape(3, -1).astype(np.float64)).reshape(3, *c.shape)
    weight = c * visible(directions)
    return (light * weight).sum(axis=(1, 2)) / c.sum()   # for L = V = 1: exactly 1


def test_cosine_directions_are_unit_in_the_hemisphere_and_cosine_weighted():
    positions = np.random.default_rng(3).normal(size=(3, 200)).astype(np.float32)
    normals = np.random.default_rng(4).normal(size=(3, 200)).astype(np.float32)
    directions, facing = cosine_directions(positions, normals, 256)
    assert facing.all()
    assert np.allclose(np.linalg.norm(directions, axis=0), 1.0, atol=1e-5)
    unit = normals / np.linalg.norm(normals, axis=0)
    cosines = np.einsum('isk,ik->sk', directions.astype(np.float64), unit)
    assert cosines.min() >= -1e-6
    # Cosine-weighted: E[cos] = 2/3, E[cos^2] = 1/2, per element, to the stratification's precision.
    assert np.abs(cosines.mean(axis=0) - 2.0 / 3.0).max() < 0.01
    assert np.abs((cosines ** 2).mean(axis=0) - 0.5).max() < 0.01
    again, _ = cosine_directions(positions, normals, 256)
    assert np.array_equal(directions, again)


def test_an_unoccluded_uniform_world_reaches_every_facing_element_whole():
    term = world_term(floor(), World("sky", (0.3, 0.5, 2.0)), None, 64).times((0.3, 0.5, 2.0))
    light = term.scale * term.factors.astype(np.float32)
    assert np.array_equal(light[:, :-1], np.broadcast_to(np.float32([[0.3], [0.5], [2.0]]), (3, len(FLOOR_X))))
    assert not light[:, -1].any()   # a zero normal faces nothing


@pytest.mark.parametrize('samples, mean_error', [(64, 0.02), (1024, 0.002)])
def test_the_sky_under_a_roof_against_its_closed_form(samples, mean_error):
    # The sampler's convergence, its rays spent evenly (a budget's spread: the test below).
    term = world_term(floor(), World("sky", (1.0, 1.0, 1.0)), roof(), samples, adaptive=False)
    got = term.factors[0, :-1].astype(np.float64)
    expected = sky_seen(FLOOR_X.astype(np.float32).astype(np.float64))
    assert np.abs(got - expected).mean() < mean_error
    assert np.abs(got - expected).max() < 5 * mean_error


def test_ambient_occlusion_sees_only_what_is_within_its_distance():
    near = ambient_occlusion(floor(), roof(), 256, 0.9)     # the roof is 1 above: out of reach
    assert np.array_equal(near[:-1], np.ones(len(FLOOR_X), np.float32))
    far = ambient_occlusion(floor(), roof(), 256, 1e4)
    assert np.abs(far[:-1] - sky_seen(FLOOR_X)).mean() < 0.008
    middle = ambient_occlusion(floor(), roof(), 1024, 2.0)
    # Within 2, the roof hides only the rays that reach it by then: cos theta >= 1/2.
    expected = [quadrature(World("white", (1.0,) * 3, np.ones((4, 8, 3), np.float32)), (0.0, 0.0, 1.0),
                           lambda d, x=x: ~((x + d[0] / np.maximum(d[2], 1e-12) < 0.0) & (d[2] >= 0.5)))[0]
                for x in FLOOR_X[::10]]
    assert np.abs(middle[:-1:10] - np.array(expected)).max() < 0.01


def test_an_image_is_read_as_cycles_reads_it_at_pixel_centres():
    pixels = sky_image()
    world = World("image", (1.0, 1.0, 1.0), pixels)
    height, width = pixels.shape[:2]
    rows, columns = np.meshgrid(np.arange(height), np.arange(width), indexing='ij')
    phi = (0.5 - (columns + 0.5) / width) * 2.0 * math.pi      # u = 0.5 - atan2(y, x) / 2 pi
    theta = (1.0 - (rows + 0.5) / height) * math.pi             # v = 1 - acos(z) / pi
    directions = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    got = world.radiance(directions)
    assert np.allclose(np.moveaxis(got, 0, -1), pixels, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize('normal', [(0.0, 0.0, 1.0), (0.6, -0.3, 0.74), (-1.0, 0.2, 0.0), (0.1, 0.0, -1.0)])
def test_the_unoccluded_light_of_an_image_against_a_quadrature(normal):
    world = World("image", (1.0, 1.0, 1.0), sky_image())
    expected = quadrature(world, normal)
    got = Sky.of(world).unoccluded(np.array(normal, np.float32).reshape(3, 1))[:, 0]
    assert np.allclose(got, expected, rtol=0.01)


def test_an_image_world_under_a_roof_against_a_quadrature():
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])   # a quarter turn: a Mapping node
    world = World("image", (1.0, 1.0, 1.0), sky_image(), turn)
    x = FLOOR_X[::6]
    term = world_term(floor(x), world, roof(), 1024)
    got = (term.scale * term.factors.astype(np.float64))[:, :-1]
    expected = np.stack([quadrature(world, (0.0, 0.0, 1.0), under_roof(x)) for x in x], axis=1)
    assert np.abs(got - expected).mean() / expected.mean() < 0.01
    assert np.abs(got - expected).max() / expected.mean() < 0.05
    unoccluded = world_term(floor(x), world, None, 64)
    open_sky = quadrature(world, (0.0, 0.0, 1.0))
    assert np.allclose(unoccluded.scale[:, 0] * unoccluded.factors[:, 0].astype(np.float64), open_sky, rtol=0.01)


def sphere_directions(steps=400):
    """Directions (3, n) uniform in solid angle over the whole sphere, for quadratures."""
    z = (np.arange(steps) + 0.5) / steps * 2.0 - 1.0
    phi = (np.arange(2 * steps) + 0.5) / (2 * steps) * 2.0 * math.pi
    zz, pp = np.meshgrid(z, phi, indexing='ij')
    s = np.sqrt(1.0 - zz * zz)
    return np.stack([s * np.cos(pp), s * np.sin(pp), zz]).reshape(3, -1)


def test_the_sky_draws_directions_in_proportion_to_its_light():
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    sky = Sky.of(World("image", (1.0, 1.0, 1.0), sky_image(), turn))
    directions = sphere_directions()
    density = sky.density(directions.astype(np.float32)).astype(np.float64)
    assert abs(density.mean() * 4.0 * math.pi - 1.0) < 1e-3        # a density: it integrates to 1
    elevation, azimuth = math.radians(40.0), (0.5 - 0.3) * 2.0 * math.pi   # the sun, in the image
    sun = turn.T @ np.array([math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                             math.sin(elevation)])
    cap = directions.T @ sun > math.cos(math.radians(8.0))
    expected = density[cap].sum() * 4.0 * math.pi / density.size   # the cap's probability
    assert expected > 5.0 * cap.mean()   # the sun's cap is drawn far more often than its solid angle
    points = unit_square_points(4096)
    drawn = sky.sample(points[0].astype(np.float32), points[1].astype(np.float32)).astype(np.float64)
    assert np.allclose(np.linalg.norm(drawn, axis=0), 1.0, atol=1e-5)
    assert abs((drawn.T @ sun > math.cos(math.radians(8.0))).mean() - expected) < 0.01


@pytest.mark.parametrize('mapping, translation', [(np.diag([1.0, 2.0, 1.0]), (0.0, 0.0, 0.0)),
                                                  (np.eye(3), (0.0, 0.0, 0.2))])
def test_a_mapping_that_stretches_or_moves_the_image_is_sampled_by_the_cosine(mapping, translation):
    world = World("image", (1.0, 1.0, 1.0), sky_image(), mapping, translation)
    assert Sky.of(world) is None
    x = FLOOR_X[::12]
    term = world_term(floor(x), world, roof(), 1024)
    got = (term.scale * term.factors.astype(np.float64))[:, :-1]
    expected = np.stack([quadrature(world, (0.0, 0.0, 1.0), under_roof(x)) for x in x], axis=1)
    assert np.abs(got - expected).mean() / expected.mean() < 0.03


def floor_corners(flat=2, x=FLOOR_X):
    """The floor's points as face corners in shuffled order: each vertex has ``flat`` corners
    on the flat floor (one normal) and one on a face tilted 30 degrees about y (a crease)."""
    positions = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1).astype(np.float32)
    vertices = np.random.default_rng(5).permutation(np.repeat(np.arange(len(x)), flat + 1))
    tilted = np.zeros(len(vertices), bool)
    tilted[np.unique(vertices, return_index=True)[1]] = True   # each vertex's first corner
    normals = np.where(tilted[:, None], [math.sin(math.pi / 6), 0.0, math.cos(math.pi / 6)], [0.0, 0.0, 1.0])
    return MeshPieces([MeshPiece(positions, normals, np.eye(4), vertices)], IDENTITY)


@pytest.mark.parametrize('bake', ['uniform', 'image', 'ao', 'soft sun'])
def test_corners_of_one_vertex_and_normal_share_their_rays_and_get_the_same_light(bake):
    def baked(source):
        caster = HalfPlane()
        occlusion = Occlusion(caster.cast, 1e6)
        if bake == 'uniform':
            values = world_term(source, World("sky", (1.0, 1.0, 1.0)), occlusion, 64).factors
        elif bake == 'image':
            values = world_term(source, World("sky", (1.0, 1.0, 1.0), sky_image()), occlusion, 64).factors
        elif bake == 'ao':
            values = ambient_occlusion(source, occlusion, 64, 2.0)
        else:
            sun = Light('Sun', 'SUN', (1.0, 1.0, 1.0), angle=0.5).prepare(np.float32)   # from straight up
            values = light_factors(source, [sun], occlusion, 16)[0]
        return np.asarray(values, np.float64), caster.rays
    shared, shared_rays = baked(floor_corners())
    alone = floor_corners()
    alone.may_repeat = False   # every corner cast on its own
    each, each_rays = baked(alone)
    if bake in ('uniform', 'image'):
        # Their budget is spread over the elements that cast: declared without repeats, each
        # corner is one, and the rays go elsewhere; the light is the same to the noise.
        assert np.abs(shared - each).mean() < 0.02 and np.abs(shared - each).max() < 0.1
    else:
        assert np.array_equal(shared, each)
    assert shared.min() < 0.5 < shared.max()   # the roof shades some corners, not all
    assert shared_rays == baked(floor_corners(flat=1))[1] < each_rays   # the rays of the distinct corners


def spread_and_even(x, world, samples):
    """The world's light (3, k) at floor points ``x`` under the roof, and the rays cast, with
    Adaptive Sampling and without."""
    results = []
    for adaptive in (True, False):
        caster = HalfPlane()
        term = world_term(floor(x), world, Occlusion(caster.cast, 1e6), samples, adaptive)
        results.append(((term.scale * term.factors.astype(np.float64))[:, :-1], caster.rays))
    return results


def assert_each_as_a_uniform_bake_at_some_count(x, world, samples, spread):
    """Each point's light is a uniform bake's at one of the budget's counts (to the two-byte
    factors' rounding, 2^-11 of each bake's brightest), not all the most."""
    first = samples // FIRST_SHARE
    at_counts = []
    for count in range(first, 4 * samples + 1, first):
        term = world_term(floor(x), world, roof(), count, False)
        at_counts.append(term.scale * term.factors[:, :-1].astype(np.float64))
    at_counts = np.stack(at_counts)
    rounding = 2.0 ** -11 * (at_counts.max(axis=(0, 2)) + spread.max(axis=1))[None, :, None]
    assert (np.abs(at_counts - spread[None]) <= rounding).all(axis=1).any(axis=0).all()
    assert not (np.abs(at_counts[-1] - spread) <= rounding[0]).all()


def test_a_budget_of_rays_goes_where_the_sky_is_uncertain_and_beats_the_same_rays_spent_evenly():
    """The floor under a roof that ends, far wider than the roof is high: far under it a point
    sees a sliver of sky, far out nearly all; the closed form is the oracle.  Each point's light
    is a uniform bake's at some count of rays (its later rays continue its first ones)."""
    x = np.linspace(-40.0, 40.0, 1601)
    expected = sky_seen(x.astype(np.float32).astype(np.float64))
    world = World("sky", (1.0,) * 3)
    (spread, spread_rays), (even, even_rays) = spread_and_even(x, world, 32)
    assert spread_rays <= even_rays
    spread_error, even_error = (np.abs(values[0] - expected).mean() for values in (spread, even))
    assert spread_error < 0.9 * even_error
    assert_each_as_a_uniform_bake_at_some_count(x, world, 32, spread)
