# SPDX-License-Identifier: GPL-3.0-or-later
"""The shadow kernels without Blender: a sun of some angle over a floor, half of it behind a
wall's edge, against a float64 quadrature of the sun's cone; which elements get refined;
soft lights' closed forms computed once shading as computed per chunk."""

import math

import numpy as np
import pytest

from lambert_bake.kernels.geometry import WorldArrays
from lambert_bake.kernels.lights import Light
from lambert_bake.kernels.methods import build_kernel
from lambert_bake.kernels.shading import Shader
from lambert_bake.kernels.rays import Occlusion
from lambert_bake.kernels.shadows import REFINE, light_factors

HALF_ANGLE = 0.2
WALL_HEIGHT = 1.0


class HalfPlane:
    """A caster: the half-plane z = WALL_HEIGHT, x < 0; counts its rays."""

    def __init__(self):
        self.rays = 0

    def cast(self, origins, directions, lengths):
        self.rays += len(origins)
        with np.errstate(divide='ignore', invalid='ignore'):
            along = (WALL_HEIGHT - origins[:, 2]) / directions[:, 2]
        crossing = origins[:, 0] + along * directions[:, 0]
        return (along > 0.0) & (along < lengths) & (crossing < 0.0)


def cone_fraction(x, steps=600):
    """The share of the cosine-weighted cone (straight up, half angle HALF_ANGLE) that passes
    the wall's edge from a floor point at ``x``: a float64 quadrature, uniform in solid angle."""
    cos_theta = 1.0 - (np.arange(steps) + 0.5) / steps * (1.0 - math.cos(HALF_ANGLE))
    phi = (np.arange(steps) + 0.5) / steps * 2.0 * math.pi
    cos_t, ph = np.meshgrid(cos_theta, phi, indexing='ij')
    sin_t = np.sqrt(1.0 - cos_t * cos_t)
    weight = cos_t   # the floor's cosine
    passes = x + WALL_HEIGHT * sin_t * np.cos(ph) / cos_t >= 0.0
    return float((weight * passes).sum() / weight.sum())


@pytest.fixture
def floor():
    x = np.linspace(-1.0, 1.0, 201)
    positions = np.stack([x, np.zeros_like(x), np.zeros_like(x)]).astype(np.float32)
    normals = np.tile(np.array([[0.0], [0.0], [1.0]], np.float32), (1, len(x)))
    return x, WorldArrays(positions, normals)


def sun_factors(source, samples, caster):
    sun = Light('Sun', 'SUN', (1.0, 1.0, 1.0), angle=2.0 * HALF_ANGLE).prepare(np.float32)
    return light_factors(source, [sun], Occlusion(caster.cast, 100.0), samples)[0].astype(np.float64)


def test_a_soft_sun_behind_an_edge_matches_the_quadrature(floor):
    x, source = floor
    fractions = sun_factors(source, 16, HalfPlane())
    expected = np.array([cone_fraction(value) for value in x])
    outside = np.abs(x) > math.tan(HALF_ANGLE) + 0.01
    assert np.array_equal(fractions[outside], expected[outside])   # exactly 0 or 1
    assert set(np.unique(expected[outside])) == {0.0, 1.0}
    penumbra = ~outside
    assert np.abs(fractions[penumbra] - expected[penumbra]).max() < 0.04   # 64 samples: steps of 1/64
    assert np.abs(fractions[penumbra] - expected[penumbra]).mean() < 0.015   # 1024 samples: 0.0012


def test_only_the_penumbra_gets_more_rays(floor):
    x, source = floor
    caster = HalfPlane()
    sun_factors(source, 16, caster)
    refined = (caster.rays - 16 * len(x)) // (REFINE * 16)
    assert caster.rays == 16 * len(x) + REFINE * 16 * refined
    width = np.count_nonzero(np.abs(x) < math.tan(HALF_ANGLE))
    assert 0.7 * width <= refined <= width + 2


def test_refinement_beats_the_base_samples_alone(floor, monkeypatch):
    x, source = floor
    expected = np.array([cone_fraction(value) for value in x])
    refined = np.abs(sun_factors(source, 16, HalfPlane()) - expected).mean()
    monkeypatch.setattr('lambert_bake.kernels.shadows.REFINE', 1)
    alone = np.abs(sun_factors(source, 16, HalfPlane()) - expected).mean()
    assert refined < 0.6 * alone, (refined, alone)


def test_soft_values_computed_once_shade_as_computed_each_time():
    """What a comparison hands every method (``Shader.soft_values``) gives the same colours."""
    rng = np.random.default_rng(3)
    positions = rng.uniform(-2.0, 2.0, (3, 3000)).astype(np.float32)
    positions[2] = 0.0
    normals = rng.normal(size=(3, 3000)).astype(np.float32)
    normals[2] = np.abs(normals[2]) + 0.5
    normals[:, :7] = 0.0   # a flattened face faces nothing
    source = WorldArrays(positions, normals)
    lights = [Light('Area', 'AREA', (40.0,) * 3, (0.3, 0.1, 2.0), shape='DISK', size=(1.0, 1.0)),
              Light('Sun', 'SUN', (2.0,) * 3, angle=0.2),
              Light('Point', 'POINT', (90.0,) * 3, (-1.0, 0.5, 1.5))]
    shader = Shader(build_kernel('INTEGRATED', 201), lights, chunk_size=1024)
    soft = shader.soft_values(source)
    assert soft[2] is None and soft[0].dtype == np.float32 and np.all(soft[0][:7] == 0.0)
    factors = [np.linspace(0.0, 1.0, 3000).astype(np.float16), None, np.full(3000, 0.5, np.float16)]
    np.testing.assert_array_equal(shader.shade(source, factors=factors, soft_values=soft),
                                  shader.shade(source, factors=factors))
    np.testing.assert_array_equal(shader.shade(source, soft_values=soft), shader.shade(source))


@pytest.mark.parametrize('shape', ['SQUARE', 'DISK'])
@pytest.mark.parametrize('spread_degrees', [60.0, 0.0])
def test_a_mirrored_area_lights_spread_lights_as_the_unmirrored_one(shape, spread_degrees):
    """A light mirrored along X (a negative scale) emits along -Z all the same: its corners
    turn the other way round, and the spread's integral must not care."""
    positions = np.array([[0.1, 0.2, -1.0], [0.4, -0.3, -0.7], [1.2, 0.1, -1.5], [-0.3, 0.45, -0.2]]).T
    normals = np.array([[0.0, 0.0, 1.0], [0.3, 0.0, 0.95], [-0.2, 0.1, 0.97], [0.0, 0.0, 1.0]]).T

    def value(mirror):
        axes = ((mirror, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
        light = Light('Area', 'AREA', (1.0, 1.0, 1.0), axes=axes, shape=shape, size=(1.0, 0.8),
                      spread=math.radians(spread_degrees)).prepare(np.float64)
        return light.shape.value(positions, normals)
    unmirrored = value(1.0)
    assert unmirrored.max() > 0.0
    np.testing.assert_allclose(value(-1.0), unmirrored, rtol=1e-12)
