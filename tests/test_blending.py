# SPDX-License-Identifier: GPL-3.0-or-later
"""Blend modes, one-channel bakes and Normalize, against the analytic point light and the
attribute's own values read back; the Byte clamping warning; live relighting blends with
the values the attribute had before it, every time."""

import bpy
import numpy as np
import pytest

from helpers import add_light, analytic_point, live_session, read_colors, relight, select_only, world_vertices

LIGHT = (0.3, -0.2, 2.0)
POWER = 200.0
LIGHT_COLOUR = (1.0, 0.5, 0.25)
REC709 = np.array([0.2126, 0.7152, 0.0722])


@pytest.fixture
def grid(scene):
    """A lit grid with a Float attribute "LambertBake" of random colours (alpha too)."""
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=2.0)
    obj = bpy.context.active_object
    add_light('POINT', location=LIGHT, energy=POWER, color=LIGHT_COLOUR)
    painted(obj, 'FLOAT_COLOR', seed=1)
    select_only(obj)
    return obj


def painted(obj, color_type, seed, name="LambertBake"):
    """Random RGBA in ``name`` of ``obj``; the values as stored, read back."""
    mesh = obj.data
    attribute = mesh.color_attributes.new(name, color_type, 'POINT')
    values = np.random.default_rng(seed).uniform(0.05, 0.95, len(mesh.vertices) * 4).astype(np.float32)
    attribute.data.foreach_set('color', values)
    return read_colors(mesh, name)


def light_of(obj):
    positions, normals = world_vertices(obj)
    return analytic_point(positions, normals, LIGHT, POWER, LIGHT_COLOUR)


def baked(obj, **options):
    select_only(obj)
    assert bpy.ops.lambert_bake.bake(**options) == {'FINISHED'}
    return read_colors(obj.data, options.get('attribute_name', "LambertBake")).astype(np.float64)


@pytest.mark.parametrize('mode', ['MULTIPLY', 'ADD'])
def test_multiply_and_add_combine_with_the_attributes_values(grid, mode):
    before = read_colors(grid.data, "LambertBake").astype(np.float64)
    got = baked(grid, blend_mode=mode)
    light = light_of(grid)
    expected = before[:, :3] * light if mode == 'MULTIPLY' else before[:, :3] + light
    np.testing.assert_allclose(got[:, :3], expected, rtol=3e-5, atol=1e-7)
    np.testing.assert_array_equal(got[:, 3], before[:, 3])   # an RGB bake keeps the alpha


def test_replace_writes_the_light_and_keeps_an_existing_alpha(grid):
    before = read_colors(grid.data, "LambertBake")
    got = baked(grid)
    np.testing.assert_allclose(got[:, :3], light_of(grid), rtol=3e-5, atol=1e-7)
    np.testing.assert_array_equal(got[:, 3], before[:, 3])


def test_a_new_attribute_takes_the_bake_whatever_the_blend_mode(grid):
    got = baked(grid, blend_mode='MULTIPLY', attribute_name="Fresh")
    np.testing.assert_allclose(got[:, :3], light_of(grid), rtol=3e-5, atol=1e-7)
    np.testing.assert_array_equal(got[:, 3], 1.0)


@pytest.mark.parametrize('channel', ['R', 'G', 'B', 'A'])
@pytest.mark.parametrize('color_type', ['FLOAT_COLOR', 'BYTE_COLOR'])
def test_one_channel_takes_the_luminance_and_the_others_stay_bit_identical(scene, channel, color_type):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=2.0)
    obj = bpy.context.active_object
    add_light('POINT', location=LIGHT, energy=POWER * 0.5, color=LIGHT_COLOUR)   # within 0..1 for Byte
    before = painted(obj, color_type, seed=2)
    got = baked(obj, channel=channel, color_type=color_type)
    column = 'RGBA'.index(channel)
    others = [index for index in range(4) if index != column]
    np.testing.assert_array_equal(got[:, others], before[:, others])
    luminance = light_of(obj) @ REC709 * 0.5
    assert luminance.max() < 1.0 and luminance.max() > 0.1
    if color_type == 'FLOAT_COLOR':
        np.testing.assert_allclose(got[:, column], luminance, rtol=3e-5, atol=1e-7)
    else:   # 8 bits: sRGB encoded colours, linear alpha
        stored = np.round(_srgb(luminance) * 255) / 255 if channel != 'A' else np.round(luminance * 255) / 255
        read = _srgb(got[:, column]) if channel != 'A' else got[:, column]
        np.testing.assert_allclose(read, stored, atol=0.6 / 255)


def _srgb(linear):
    linear = np.asarray(linear, np.float64)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(np.maximum(linear, 0.0), 1 / 2.4) - 0.055)


def test_normalize_maps_the_brightest_value_of_every_object_to_exactly_one(grid):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=10, y_subdivisions=10, size=1.0, location=(0.3, -0.2, 1.0))
    near = bpy.context.active_object
    select_only(grid, near)
    assert bpy.ops.lambert_bake.bake(normalize=True, attribute_name="Normalized") == {'FINISHED'}
    far_values = read_colors(grid.data, "Normalized")[:, :3].astype(np.float64)
    near_values = read_colors(near.data, "Normalized")[:, :3].astype(np.float64)
    assert max(far_values.max(), near_values.max()) == 1.0
    assert near_values.max() == 1.0   # the nearer grid holds the brightest value
    brightest = light_of(near).max()
    np.testing.assert_allclose(far_values, light_of(grid) / brightest, rtol=5e-5, atol=1e-7)
    np.testing.assert_allclose(near_values, light_of(near) / brightest, rtol=5e-5, atol=1e-7)


@pytest.mark.parametrize('negative', ['all of it', 'a part'])
def test_normalize_with_negative_light_keeps_the_sign(grid, negative):
    """Normalize divides by the largest magnitude: a negative light stays negative."""
    light = next(obj for obj in bpy.data.objects if obj.type == 'LIGHT')
    light.data.energy = -POWER
    expected = -light_of(grid)
    if negative == 'a part':   # a weaker positive light beside: the largest magnitude is the negative one's
        add_light('POINT', "Positive", location=(-0.8, 0.6, 3.0), energy=0.3 * POWER, color=(0.2, 1.0, 1.0))
        positions, normals = world_vertices(grid)
        expected = expected + analytic_point(positions, normals, (-0.8, 0.6, 3.0), 0.3 * POWER, (0.2, 1.0, 1.0))
    got = baked(grid, normalize=True, attribute_name="Normalized")[:, :3]
    assert got.min() == -1.0 and np.abs(got).max() == 1.0
    np.testing.assert_allclose(got, expected / np.abs(expected).max(), rtol=5e-5, atol=1e-7)


def test_normalize_reports_its_factor(grid):
    from lambert_bake.engine import BakeSettings, bake
    result = bake(bpy.context, BakeSettings(normalize=True, channel='G', shadows=False))
    brightest = (light_of(grid) @ REC709).max()
    assert result.normalization == pytest.approx(1.0 / brightest, rel=3e-5)
    assert "normalized by" in result.summary(BakeSettings(normalize=True))


def test_a_byte_bake_that_clamps_warns_with_the_share_of_clamped_elements(grid):
    from lambert_bake.engine import BakeSettings, bake
    result = bake(bpy.context, BakeSettings(color_type='BYTE_COLOR', attribute_name="Bytes", shadows=False))
    share = np.mean(np.any(light_of(grid) > 1.0, axis=1))
    assert 0.05 < share < 0.95
    (warning,) = [text for text in result.warnings if "clamped" in text]
    assert f"{share:.1%}" in warning
    assert result.clamped == round(share * len(grid.data.vertices))
    normalized = bake(bpy.context, BakeSettings(color_type='BYTE_COLOR', attribute_name="Bytes", normalize=True,
                                                shadows=False))
    assert normalized.clamped == 0 and not normalized.warnings


def test_live_relighting_multiplies_onto_the_values_from_before_it_each_time(grid):
    scene = bpy.context.scene
    scene.lambert_bake.blend_mode = 'MULTIPLY'
    before = read_colors(grid.data, "LambertBake").astype(np.float64)
    light = next(obj for obj in scene.objects if obj.type == 'LIGHT')
    with live_session(grid):
        for step in range(2):
            light.location.x += 0.2
            relight()
            got = read_colors(grid.data, "LambertBake").astype(np.float64)
            positions, normals = world_vertices(grid)
            expected = before[:, :3] * analytic_point(positions, normals, light.location, POWER, LIGHT_COLOUR)
            np.testing.assert_allclose(got[:, :3], expected, rtol=3e-5, atol=1e-7)


def test_a_multiplied_bake_is_undone_to_the_painted_values(grid):
    before, name = read_colors(grid.data, "LambertBake"), grid.name
    bpy.ops.ed.undo_push(message="painted")
    select_only(grid)
    assert bpy.ops.lambert_bake.bake('EXEC_DEFAULT', True, blend_mode='MULTIPLY', channel='A') == {'FINISHED'}
    assert not np.array_equal(read_colors(grid.data, "LambertBake"), before)
    bpy.ops.ed.undo()
    obj = bpy.data.objects[name]
    np.testing.assert_array_equal(read_colors(obj.data, "LambertBake"), before)


def test_blend_mode_and_channel_are_checked(grid):
    from lambert_bake.engine import BakeError, BakeSettings
    for settings in (BakeSettings(blend_mode='SCREEN'), BakeSettings(channel='RG')):
        with pytest.raises(BakeError, match="must be one of"):
            settings.check()


def test_live_relighting_reads_the_base_again_after_the_mesh_is_edited(grid):
    import bmesh
    bpy.context.scene.lambert_bake.blend_mode = 'MULTIPLY'
    light = next(obj for obj in bpy.context.scene.objects if obj.type == 'LIGHT')
    with live_session(grid):
        mesh = bmesh.new()
        mesh.from_mesh(grid.data)
        bmesh.ops.subdivide_edges(mesh, edges=mesh.edges[:10], cuts=1)
        mesh.to_mesh(grid.data)
        mesh.free()
        grid.data.update()
        before = read_colors(grid.data, "LambertBake").astype(np.float64)   # the edit's interpolated colours
        light.location.x += 0.2
        relight()
        positions, normals = world_vertices(grid)
        expected = before[:, :3] * analytic_point(positions, normals, light.location, POWER, LIGHT_COLOUR)
        np.testing.assert_allclose(read_colors(grid.data, "LambertBake")[:, :3], expected, rtol=3e-5, atol=1e-7)


def test_normalize_with_nothing_to_bake_bakes_nothing(scene):
    empty = bpy.data.objects.new("Empty Mesh", bpy.data.meshes.new("Empty Mesh"))
    scene.collection.objects.link(empty)
    add_light('POINT', location=LIGHT, energy=POWER)
    select_only(empty)
    assert bpy.ops.lambert_bake.bake(normalize=True) == {'FINISHED'}
    assert "LambertBake" not in empty.data.attributes


def test_normalize_over_several_batches_is_the_one_batch_bake(grid, monkeypatch):
    from lambert_bake.engine.bake import pipeline
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=10, y_subdivisions=10, size=1.0, location=(0.3, -0.2, 1.0))
    near = bpy.context.active_object
    select_only(grid, near)

    def normalized(name):
        assert bpy.ops.lambert_bake.bake(normalize=True, attribute_name=name) == {'FINISHED'}
        return [read_colors(obj.data, name) for obj in (grid, near)]
    together = normalized("One Batch")
    monkeypatch.setattr(pipeline, 'BATCH_ELEMENTS', 100)   # each mesh its own batch
    for apart, one in zip(normalized("Batches"), together):
        np.testing.assert_array_equal(apart, one)
