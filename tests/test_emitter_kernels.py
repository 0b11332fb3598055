# SPDX-License-Identifier: GPL-3.0-or-later
"""Emissive triangles as lights, in numpy alone: the exact unoccluded light, the sampled
estimate converging to it, and a closed mesh lighting from its outer side only."""

import math

import numpy as np

from lambert_bake.kernels import emitters
from lambert_bake.kernels.geometry import WorldArrays
from lambert_bake.kernels.rays import finished


def square(centre, side, normal_up=False):
    """Two triangles of a square ``side`` wide at ``centre``, parallel to the floor, facing
    down (or up)."""
    x, y, z = centre
    h = side / 2.0
    corners = [[x - h, y - h, z], [x + h, y - h, z], [x + h, y + h, z], [x - h, y + h, z]]
    triangles = np.array([[corners[0], corners[2], corners[1]], [corners[0], corners[3], corners[2]]])
    return triangles[:, ::-1] if normal_up else triangles


def floor_points(count=400):
    rng = np.random.default_rng(3)
    positions = np.vstack([rng.uniform(-1.0, 1.0, (2, count)), np.zeros((1, count))]).astype(np.float32)
    normals = np.tile(np.array([[0.0], [0.0], [1.0]], np.float32), (1, count))
    return WorldArrays(positions, normals, spacing=0.01)


def light(corners, radiance, closed, source, samples=16, pairs=None):
    lit = emitters.Emitters.of(np.asarray(corners, np.float32), np.asarray(radiance, np.float32),
                               np.asarray(closed, bool))
    if pairs is not None:
        emitters.CLOSED_FORM_PAIRS, before = pairs, emitters.CLOSED_FORM_PAIRS
    try:
        return finished(emitters.emitted_light_steps(source, lit, None, samples))
    finally:
        if pairs is not None:
            emitters.CLOSED_FORM_PAIRS = before


def test_a_wide_panel_lights_a_point_under_it_as_its_radiance():
    """Under an emitter that fills the sky, a diffuse bake takes its radiance (irradiance pi L,
    over pi); the panel's light falls with its solid angle off its edge as the float64
    form factor of a square to a point under its centre says."""
    source = WorldArrays(np.zeros((3, 1), np.float32), np.array([[0.0], [0.0], [1.0]], np.float32), spacing=0.01)
    wide = light(square((0.0, 0.0, 1.0), 1e4), [[2.0, 1.0, 0.5]] * 2, [False] * 2, source)
    assert np.allclose(wide[:, 0], [2.0, 1.0, 0.5], rtol=1e-3)
    side, height = 1.0, 0.7
    a = side / 2.0 / height
    # A square's form factor from a point on the normal through its centre (Howell's catalogue, B-1).
    factor = 2.0 / math.pi * (a / math.sqrt(1 + a * a) * math.atan(a / math.sqrt(1 + a * a))) * 2.0
    panel = light(square((0.0, 0.0, height), side), [[1.0, 1.0, 1.0]] * 2, [False] * 2, source)
    assert panel[0, 0] == np.float32(panel[0, 0]) and abs(panel[0, 0] - factor) < 1e-4 * factor


def test_both_sides_of_an_open_panel_emit_and_a_closed_mesh_only_outwards():
    source = floor_points()
    down = light(square((0.2, 0.1, 0.5), 0.4), [[1.0, 1.0, 1.0]] * 2, [False] * 2, source)
    up = light(square((0.2, 0.1, 0.5), 0.4, normal_up=True), [[1.0, 1.0, 1.0]] * 2, [False] * 2, source)
    assert np.allclose(down, up, rtol=1e-5) and down.min() > 0.0
    # A closed box of those panels: the floor sees its bottom, facing down, whose inner side
    # (the lid's, facing down too) lights nothing outside.
    bottom, lid = square((0.2, 0.1, 0.5), 0.4), square((0.2, 0.1, 0.6), 0.4, normal_up=True)
    box = light(np.concatenate([bottom, lid]), [[1.0, 1.0, 1.0]] * 4, [True] * 4, source)
    assert np.allclose(box, down, rtol=1e-5)


def test_many_triangles_are_sampled_by_power_and_converge_to_the_exact_light():
    source = floor_points()
    rng = np.random.default_rng(5)
    centres = rng.uniform([-0.5, -0.5, 0.4], [0.5, 0.5, 0.6], (40, 3))
    corners = np.concatenate([square(centre, 0.1) for centre in centres])
    radiance = np.repeat(rng.uniform(0.5, 2.0, (40, 3)), 2, axis=0)
    exact = light(corners, radiance, [False] * 80, source)
    errors = []
    for samples in (16, 256):
        sampled = light(corners, radiance, [False] * 80, source, samples, pairs=0)
        assert abs(sampled.sum() / exact.sum() - 1.0) < 0.02
        errors.append(np.abs(sampled - exact).mean() / exact.mean())
    assert errors[1] < 0.03 and errors[1] < errors[0] / 2.5, errors
