# SPDX-License-Identifier: GPL-3.0-or-later
"""An Environment Texture lights the bake as Cycles renders it, against converged Cycles:
every colour space (through Blender's own colour management), pixels that are not finite,
every interpolation, every Mapping type and a scale of 0, an image sequence's frame."""

import math
import pathlib

import bpy
import numpy as np
import pytest

from helpers import cycles_bake_world, cycles_stage, read_colors, select_only
from procedural_sky import node_world, sky_image

CONVERGED = 1024


@pytest.fixture
def stage(scene):
    """A floor and a ball beside it (every way a normal can face), Cycles set up; shadows on."""
    cycles_stage(scene, scene.world)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=12, y_subdivisions=12, size=3.0)
    floor = bpy.context.active_object
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8, radius=0.5, location=(0.0, 0.0, 1.5))
    return floor, bpy.context.active_object


def ours(obj, name="LambertBake", **options):
    select_only(obj)
    assert bpy.ops.lambert_bake.bake(attribute_name=name, **options) == {'FINISHED'}
    return read_colors(obj.data, name)[:, :3].astype(np.float64)


def assert_as_converged_cycles(objects, median=0.02, mean=0.04, reference=None):
    """Each object's bake against Cycles' (in the world ``reference()`` makes, when given):
    per channel, the median ratio within ``median`` and the mean absolute error within
    ``mean`` of the mean."""
    baked = [ours(obj) for obj in objects]
    if reference is not None:
        reference()
    for obj, got in zip(objects, baked):
        expected = cycles_bake_world(obj, CONVERGED)
        lit = expected.max(axis=1) > 1e-3
        assert lit.mean() > 0.5
        ratio = np.median(got[lit] / np.maximum(expected[lit], 1e-9), axis=0)
        error = np.abs(got - expected).mean(axis=0) / np.maximum(expected.mean(axis=0), 1e-9)
        assert np.all(np.abs(ratio - 1.0) < median) and np.all(error < mean), (obj.name, ratio, error)


def texture_world(scene, image, strength=1.0):
    """A world of ``image`` through an Environment Texture (returned)."""
    world = node_world(scene)
    tree = world.node_tree
    texture = tree.nodes.new('ShaderNodeTexEnvironment')
    texture.image = image
    tree.links.new(texture.outputs['Color'], tree.nodes['Background'].inputs['Color'])
    tree.nodes['Background'].inputs['Strength'].default_value = strength
    return texture


def saved_image(folder, name, pixels, file_format, colorspace=None):
    """``pixels`` (H, W, 3 or 4) written as a file and loaded back, as an artist's image is."""
    height, width = pixels.shape[:2]
    if pixels.shape[2] == 3:
        pixels = np.concatenate([pixels, np.ones((height, width, 1), np.float32)], axis=-1)
    image = bpy.data.images.new(name, width, height, float_buffer=file_format == 'OPEN_EXR')
    image.pixels.foreach_set(pixels.astype(np.float32).ravel())
    suffix = {'OPEN_EXR': '.exr', 'PNG': '.png'}[file_format]
    image.filepath_raw = str(pathlib.Path(folder) / (name + suffix))
    image.file_format = file_format
    image.save()
    bpy.data.images.remove(image)
    loaded = bpy.data.images.load(str(pathlib.Path(folder) / (name + suffix)))
    if colorspace:
        loaded.colorspace_settings.name = colorspace
    return loaded


def banded_sky(width=32, height=16):
    """Coloured bands (H, W, 3) in [0, 1], bottom row first: a sky 8 bits hold."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    return np.stack([0.2 + 0.7 * v[:, None] * np.ones(width), 0.3 + 0.5 * np.abs(np.sin(3.0 * math.pi * u))[None]
                     * np.ones((height, 1)), 0.9 - 0.6 * v[:, None] * np.ones(width)], axis=-1).astype(np.float32)


@pytest.mark.parametrize('colorspace', ['Display P3', 'Gamma 2.2 Encoded Rec.709', 'Linear Rec.709', 'Non-Color'])
def test_an_8_bit_image_in_any_colour_space_as_cycles(stage, tmp_path, colorspace):
    if colorspace not in bpy.types.ColorManagedInputColorspaceSettings.bl_rna.properties['name'].enum_items:
        pytest.skip(f"this Blender has no {colorspace}")
    texture_world(bpy.context.scene, saved_image(tmp_path, "Bands", banded_sky(), 'PNG', colorspace), 3.0)
    assert_as_converged_cycles(stage)


@pytest.mark.parametrize('colorspace', ['ACEScg', 'Linear Rec.2020'])
def test_a_float_image_in_a_wide_gamut_as_cycles(stage, tmp_path, colorspace):
    texture_world(bpy.context.scene, saved_image(tmp_path, "Wide", 2.0 * banded_sky(), 'OPEN_EXR', colorspace))
    assert_as_converged_cycles(stage)


@pytest.mark.parametrize('flaw', ['infinite', 'NaN'])
def test_a_pixel_that_is_not_finite_is_black_as_in_cycles(stage, tmp_path, flaw):
    pixels = sky_image(48, 24, sun=8.0)
    if flaw == 'infinite':
        pixels[3, 40] = -np.inf
        if bpy.app.version >= (5, 0, 0):   # Blender 4.2 writes a positive infinity as 1.2e16
            pixels[20, 5] = np.inf
    else:
        pixels[18, 30, 1] = np.nan
    texture = texture_world(bpy.context.scene, saved_image(tmp_path, "Broken", pixels, 'OPEN_EXR'))

    def black():   # Cycles 4.2 bakes NaN from a NaN pixel: its reference has the pixel black
        texture.image = saved_image(tmp_path, "Black", np.where(np.isfinite(pixels), pixels, 0.0), 'OPEN_EXR')
    # Cycles' importance map puts this sun 1.5-2 % low: the floor's median is 1.018 times its at 256
    # rays spent evenly, so 2 % would leave the rays' own noise 0.2 %.
    assert_as_converged_cycles(stage, median=0.025,
                               reference=black if flaw == 'NaN' and bpy.app.version < (5, 0, 0) else None)


def spot_sky():
    """A bright pixel in a dark 2 x 3 image: where interpolations differ most (Closest and
    Linear by 8 to 15 % on the ball, Cubic by 16 to 58 %)."""
    pixels = np.full((2, 3, 3), 0.1, np.float32)
    pixels[1, 0] = (6.0, 5.0, 4.0)
    return pixels


@pytest.mark.parametrize('interpolation', ['Closest', 'Cubic', 'Smart'])
def test_every_interpolation_as_cycles(stage, tmp_path, interpolation):
    floor, ball = stage
    texture = texture_world(bpy.context.scene, saved_image(tmp_path, "Spot", spot_sky(), 'OPEN_EXR'))
    linear = ours(ball, "Linear")
    texture.interpolation = interpolation
    assert_as_converged_cycles(stage)
    # The interpolation matters here, so that a bake that ignored it would fail.
    assert np.abs(ours(ball) - linear).mean() > 0.04 * linear.mean()


def mapped_world(scene, vector_type, scale, tmp_path):
    texture = texture_world(scene, saved_image(tmp_path, "Sky", sky_image(64, 32, sun=10.0), 'OPEN_EXR'))
    tree = texture.id_data
    mapping = tree.nodes.new('ShaderNodeMapping')
    mapping.vector_type = vector_type
    mapping.inputs['Rotation'].default_value = (0.4, -0.2, 1.1)
    mapping.inputs['Scale'].default_value = scale
    if 'Location' in mapping.inputs and vector_type in ('POINT', 'TEXTURE'):
        mapping.inputs['Location'].default_value = (0.2, -0.1, 0.3)
    coordinates = tree.nodes.new('ShaderNodeTexCoord')
    tree.links.new(coordinates.outputs['Generated'], mapping.inputs['Vector'])
    tree.links.new(mapping.outputs['Vector'], texture.inputs['Vector'])


@pytest.mark.parametrize('vector_type', ['POINT', 'TEXTURE', 'VECTOR', 'NORMAL'])
def test_every_mapping_type_as_cycles(stage, tmp_path, vector_type):
    mapped_world(bpy.context.scene, vector_type, (1.0, 1.5, 0.7), tmp_path)
    assert_as_converged_cycles(stage)


@pytest.mark.parametrize('vector_type', ['POINT', 'TEXTURE', 'NORMAL'])
def test_a_mapping_scale_of_zero_as_cycles(stage, tmp_path, vector_type):
    mapped_world(bpy.context.scene, vector_type, (1.0, 0.0, 1.0), tmp_path)
    assert_as_converged_cycles(stage)


def test_an_image_sequence_lights_with_the_frame_cycles_uses(stage, tmp_path):
    for frame, tint in enumerate(TINTS, 1):
        saved_image(tmp_path, f"seq_{frame:04d}", banded_sky() * np.float32(tint), 'OPEN_EXR')
    sequence = bpy.data.images.load(str(tmp_path / "seq_0001.exr"))
    sequence.source = 'SEQUENCE'
    assert_lit_by_frame(stage, sequence, 2)


TINTS = [(1.0, 0.2, 0.2), (0.2, 1.0, 0.2), (0.2, 0.2, 1.0)]   # a red, a green and a blue frame


def assert_lit_by_frame(stage, frames, frame):
    """At ``frame``, the world of ``frames`` (TINTS) lights the bake as Cycles, in that frame's colour."""
    scene = bpy.context.scene
    texture = texture_world(scene, frames)
    texture.image_user.frame_duration, texture.image_user.frame_start = len(TINTS), 1
    scene.frame_set(frame)
    assert_as_converged_cycles(stage)
    got = ours(stage[1])
    others = [channel for channel in range(3) if channel != frame - 1]
    assert got[:, frame - 1].mean() > 2.0 * got[:, others].mean()


def movie(folder, tints):
    """A lossless movie (PNG frames in Matroska) of one coloured frame per tint, 32 x 16."""
    maker = bpy.data.scenes.new("Maker")
    editor = maker.sequence_editor_create()
    strips = editor.strips if hasattr(editor, 'strips') else editor.sequences
    span = {'length': 1} if bpy.app.version >= (5, 0, 0) else {}   # Blender 5 takes a length, 4.2 an end
    for frame, tint in enumerate(tints, 1):
        strips.new_effect(f"Frame {frame}", 'COLOR', channel=1, frame_start=frame,
                          **(span or {'frame_end': frame + 1})).color = tint
    maker.frame_start, maker.frame_end = 1, len(tints)
    render = maker.render
    render.resolution_x, render.resolution_y, render.resolution_percentage = 32, 16, 100
    if hasattr(render.image_settings, 'media_type'):   # Blender 5 keeps movies apart from images
        render.image_settings.media_type = 'VIDEO'
    render.image_settings.file_format = 'FFMPEG'
    render.ffmpeg.format, render.ffmpeg.codec = 'MKV', 'PNG'
    render.filepath = str(pathlib.Path(folder) / "sky.mkv")
    with bpy.context.temp_override(scene=maker):
        bpy.ops.render.render(animation=True)
    bpy.data.scenes.remove(maker)
    return bpy.data.images.load(str(pathlib.Path(folder) / "sky.mkv"))


@pytest.mark.skipif(not bpy.app.ffmpeg.supported, reason="this Blender makes no movie")
def test_a_movie_lights_with_the_frame_cycles_uses(stage, tmp_path):
    clip = movie(tmp_path, TINTS)
    assert clip.source == 'MOVIE'
    assert_lit_by_frame(stage, clip, 3)
