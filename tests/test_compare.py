# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison: the paper's eq. 6 and masks, the files it writes, and bad input."""

import json

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, select_only
from lambert_bake.kernels.methods import MethodSpec
from lambert_bake.engine.compare import images, run

if not hasattr(bpy.utils, 'expose_bundled_modules'):
    pytest.skip("this bpy module (before 4.4) has no OpenImageIO to expose", allow_module_level=True)
oiio = images.openimageio()

METHOD_KEYS = ['method', 'table_size', 'rounding', 'kernel_ms_median', 'end_to_end_ms_median', 'mvl_per_s',
               'speed_vs_reference', 'vertex_mean_abs_error', 'vertex_max_abs_error', 'image_eq6_percent',
               'differing_pixel_fraction', 'image_max_abs_diff', 'psnr_db', 'render_file', 'absdiff_file',
               'mask_file']


def image(pixels):
    """An 8-bit OIIO image from an (H, W, 3) uint8 array."""
    height, width, channels = pixels.shape
    buffer = oiio.ImageBuf(oiio.ImageSpec(width, height, channels, oiio.UINT8))
    buffer.set_pixels(oiio.ROI(0, width, 0, height, 0, 1, 0, channels), pixels)
    return buffer


def read_png(path):
    return images.to_array(images.read_image(path)).astype(np.int64)


# --- eq. 6 on synthetic images ------------------------------------------------------

@pytest.mark.parametrize('width,height', [(7, 5), (64, 48)])
def test_one_level_on_one_pixel(width, height):
    reference = np.full((height, width, 3), 100, np.uint8)
    method = reference.copy()
    method[2, 3, 1] += 1
    difference = images.compare_images(image(method), image(reference))
    assert difference.eq6_percent == pytest.approx(100.0 / (255 * 3 * width * height), rel=1e-6)
    assert difference.differing_fraction == pytest.approx(1.0 / (width * height))
    assert difference.max_abs_diff == 1
    assert difference.psnr_db == pytest.approx(10 * np.log10(3 * width * height * 255 ** 2 / 1.0), rel=1e-4)


def test_identical_images_give_zero():
    pixels = np.random.default_rng(1).integers(0, 256, (30, 40, 3), dtype=np.uint8)
    difference = images.compare_images(image(pixels), image(pixels.copy()))
    assert (difference.eq6_percent, difference.differing_fraction, difference.max_abs_diff) == (0.0, 0.0, 0)
    assert difference.psnr_db is None


def test_eq6_sums_every_channel():
    rng = np.random.default_rng(2)
    reference = rng.integers(0, 256, (20, 30, 3), dtype=np.uint8)
    method = np.clip(reference.astype(int) + rng.integers(-3, 4, reference.shape), 0, 255).astype(np.uint8)
    expected = np.abs(method.astype(int) - reference).sum() / (3 * 20 * 30) / 255 * 100
    assert images.compare_images(image(method), image(reference)).eq6_percent == pytest.approx(expected)


def test_mask_is_white_exactly_where_any_channel_differs():
    rng = np.random.default_rng(3)
    reference = rng.integers(0, 250, (16, 24, 3), dtype=np.uint8)
    method = reference.copy()
    spots = [(0, 0, 0), (5, 7, 2), (15, 23, 1), (8, 8, 0)]
    for y, x, channel in spots:
        method[y, x, channel] += 1 + channel
    mask = images.to_array(images.difference_mask(image(method), image(reference)))
    expected = np.zeros((16, 24), bool)
    for y, x, _ in spots:
        expected[y, x] = True
    assert mask.shape == (16, 24, 3)
    np.testing.assert_array_equal(mask[..., 0] == 255, expected)
    assert set(np.unique(mask)) <= {0, 255}


# --- a comparison on a small scene -----------------------------------------------------

@pytest.fixture
def small_scene(scene):
    spheres = [add_sphere("Left", location=(-1.5, 0.0, 0.0)), add_sphere("Right", location=(1.5, 0.0, 0.0))]
    add_light('POINT', location=(0.0, -3.0, 3.0), energy=400.0, color=(1.0, 0.8, 0.6))
    add_light('SUN', target=(0.4, 0.5, -1.0), energy=1.5)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -8.0, 3.0)
    camera.rotation_euler = (1.2, 0.0, 0.0)
    scene.camera = camera
    spheres[0].data.color_attributes.new("Paint", 'BYTE_COLOR', 'CORNER')
    select_only(*spheres)
    return spheres


def render_settings(scene):
    return (scene.render.engine, scene.display.shading.light, scene.display.shading.color_type,
            scene.view_settings.view_transform, scene.render.resolution_x, scene.render.resolution_y,
            scene.display.render_aa, scene.render.filepath, scene.render.image_settings.file_format,
            scene.camera)


def scene_state(scene):
    return (render_settings(scene), [obj.name for obj in bpy.context.selected_objects],
            bpy.context.view_layer.objects.active.name,
            {obj.name: (obj.data.color_attributes.active_color_name, obj.data.color_attributes.default_color_name)
             for obj in scene.objects if obj.type == 'MESH'},
            len(bpy.data.objects), len(bpy.data.cameras), len(bpy.data.images))


def strict(text):
    """JSON as a strict parser reads it: a bare NaN or Infinity is an error."""
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_a_report_with_nan_is_written_as_strict_json():
    from lambert_bake.engine.compare.reports import strict_json
    text = strict_json({'psnr_db': float('inf'), 'methods': [{'error': float('nan'), 'ms': 1.5}]})
    assert strict(text) == {'psnr_db': None, 'methods': [{'error': None, 'ms': 1.5}]}


def run_compare(tmp_path, **options):
    assert bpy.ops.lambert_bake.compare(directory=str(tmp_path), **options) == {'FINISHED'}
    (folder,) = [path for path in tmp_path.iterdir() if path.is_dir()]
    return folder, strict((folder / "report.json").read_text())


@pytest.fixture
def compared(small_scene, tmp_path):
    before = scene_state(bpy.context.scene)
    folder, report = run_compare(tmp_path)
    return folder, report, before, small_scene


def test_default_list_is_the_papers(compared):
    _, report, _, _ = compared
    assert [entry['label'] for entry in report['methods']] == [
        "REFERENCE", "SQRT_TABLE 21", "SQRT_TABLE 201", "SQRT_TABLE 2001",
        "INTEGRATED 21", "INTEGRATED 201", "INTEGRATED 2001"]


def test_every_file_is_written_and_reads_back(compared):
    folder, report, _, _ = compared
    for entry in report['methods']:
        for key in ('render_file', 'absdiff_file', 'mask_file'):
            buffer = images.read_image(folder / entry[key])
            assert (buffer.spec().width, buffer.spec().height, buffer.spec().nchannels) == (960, 540, 3)
    for name in ("contact_sheet.png", "chart.png"):
        buffer = images.read_image(folder / name)
        assert buffer.spec().width > 500 and buffer.spec().height > 200
    assert (folder / "report.md").read_text().startswith("# Lambert Bake comparison")
    assert not list(folder.glob(".*")), "a temporary file was left behind"


def test_report_has_every_key(compared):
    _, report, _, _ = compared
    assert {'objects', 'vertices', 'lights', 'resolution'} <= set(report['scene'])
    assert report['scene']['vertices'] == sum(len(obj.data.vertices) for obj in bpy.data.objects
                                              if obj.type == 'MESH')
    assert report['scene']['resolution'] == [960, 540] and report['scene']['light_count'] == 2
    assert {'blender', 'numpy', 'openimageio', 'cpu'} <= set(report['environment'])
    assert report['environment']['blender'] == bpy.app.version_string
    for entry in report['methods']:
        assert set(METHOD_KEYS) <= set(entry), set(METHOD_KEYS) - set(entry)
        assert entry['kernel_ms_median'] > 0 and entry['end_to_end_ms_median'] > entry['kernel_ms_median']
        assert len(entry['kernel_ms_runs']) >= 5


def test_report_values_agree_with_a_recomputation(compared):
    """The scene facts from the scene, each method's vertex errors from its attribute read back
    against the analytic light (mathutils geometry, float64), the timings from their runs."""
    import statistics
    from helpers import analytic_point, analytic_sun, cycles_vertices, read_colors
    _, report, _, spheres = compared
    scene = report['scene']
    assert sorted(scene['objects']) == sorted(sphere.name for sphere in spheres)
    assert sorted((light['name'], light['type']) for light in scene['lights']) == [('Point', 'POINT'), ('Sun', 'SUN')]
    assert scene['camera'] == "Camera" and scene['domain'] == 'POINT'
    assert report['environment']['numpy'] == np.__version__ and report['environment']['openimageio'] == oiio.__version__
    point, sun = bpy.data.objects["Point"], bpy.data.objects["Sun"]
    expected = []
    for sphere in spheres:
        expected.append(cycles_vertices(sphere, lambda positions, normals, faces: analytic_point(
            positions, normals, tuple(point.location), 400.0, (1.0, 0.8, 0.6), faces)
            + analytic_sun(normals, np.array(sun.matrix_world.to_3x3().col[2]), 1.5, faces=faces)))
    expected = np.concatenate(expected)
    scale = expected.max()
    for entry in report['methods']:
        baked = np.concatenate([read_colors(sphere.data, entry['attribute'])[:, :3] for sphere in spheres])
        error = np.abs(baked - expected)
        assert entry['vertex_mean_abs_error'] == pytest.approx(error.mean(), rel=0.01, abs=1e-6 * scale)
        assert entry['vertex_max_abs_error'] == pytest.approx(error.max(), rel=0.01, abs=1e-6 * scale)
        assert entry['kernel_ms_median'] == pytest.approx(statistics.median(entry['kernel_ms_runs']))
    assert report['measurement']['absdiff_scale'] == images.absdiff_factor(
        max(entry['image_max_abs_diff'] for entry in report['methods']))


def test_figures_agree_with_the_written_pngs(compared):
    folder, report, _, _ = compared
    reference = read_png(folder / "REFERENCE.png")
    factor = report['measurement']['absdiff_scale']
    for entry in report['methods']:
        render = read_png(folder / entry['render_file'])
        difference = np.abs(render - reference)
        differs = difference.max(axis=2) > 0
        assert entry['image_eq6_percent'] == pytest.approx(difference.sum() / difference.size / 255 * 100, rel=1e-6)
        assert entry['differing_pixel_fraction'] == pytest.approx(differs.mean())
        assert entry['image_max_abs_diff'] == difference.max()
        np.testing.assert_array_equal(read_png(folder / entry['mask_file'])[..., 0] == 255, differs)
        np.testing.assert_array_equal(read_png(folder / entry['absdiff_file']), np.minimum(difference * factor, 255))


def test_speed_figures_are_consistent(compared):
    _, report, _, _ = compared
    vertex_lights = report['scene']['vertices'] * report['scene']['light_count']
    reference = report['methods'][0]
    assert reference['speed_vs_reference'] == 1.0
    for entry in report['methods']:
        assert entry['mvl_per_s'] == pytest.approx(vertex_lights / entry['kernel_ms_median'] / 1000.0)
        assert entry['speed_vs_reference'] == pytest.approx(reference['kernel_ms_median'] / entry['kernel_ms_median'])


def test_errors_fall_as_the_table_grows(compared):
    _, report, _, _ = compared
    by_label = {entry['label']: entry for entry in report['methods']}
    assert by_label["REFERENCE"]['image_eq6_percent'] == 0.0
    assert by_label["REFERENCE"]['vertex_max_abs_error'] < 1e-5
    for method in ("SQRT_TABLE", "INTEGRATED"):
        for key in ('vertex_mean_abs_error', 'vertex_max_abs_error', 'image_eq6_percent'):
            values = [by_label[f"{method} {size}"][key] for size in (21, 201, 2001)]
            assert values[0] > values[1] > values[2], (method, key, values)


def test_scene_is_restored_and_attributes_kept(compared):
    _, report, before, spheres = compared
    assert scene_state(bpy.context.scene) == before
    for sphere in spheres:
        names = {attribute.name for attribute in sphere.data.color_attributes}
        assert {entry['attribute'] for entry in report['methods']} <= names
        assert "LambertBake_INTEGRATED_2001" in names


def test_attributes_removed_unless_kept(small_scene, tmp_path):
    before = {sphere.name: sorted(a.name for a in sphere.data.attributes) for sphere in small_scene}
    run_compare(tmp_path, keep_attributes=False)
    assert {sphere.name: sorted(a.name for a in sphere.data.attributes) for sphere in small_scene} == before


def test_runs_never_overwrite(small_scene, tmp_path):
    bpy.context.scene.lambert_bake.compare_methods_filled = True  # an explicit list: two entries
    for spec in (MethodSpec('INTEGRATED', 21), MethodSpec('SQRT_TABLE', 201, 'NEAREST')):
        item = bpy.context.scene.lambert_bake.compare_methods.add()
        item.method, item.table_size, item.rounding = spec.method, spec.table_size, spec.rounding
    for _ in range(2):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    folders = sorted(path for path in tmp_path.iterdir() if path.is_dir())
    assert len(folders) == 2
    for folder in folders:
        report = strict((folder / "report.json").read_text())
        assert [entry['label'] for entry in report['methods']] == [
            "REFERENCE", "INTEGRATED 21", "SQRT_TABLE 201 NEAREST"]


# --- bad input ----------------------------------------------------------------------------

def test_no_camera_frames_a_temporary_one(small_scene, tmp_path):
    scene = bpy.context.scene
    camera = scene.camera
    scene.camera = None
    bpy.data.objects.remove(camera)
    before = scene_state(scene)
    folder, report = run_compare(tmp_path)
    assert report['scene']['camera'] is None
    assert scene_state(scene) == before and scene.camera is None
    render = read_png(folder / "REFERENCE.png")
    assert (render.max(axis=2) > 60).mean() > 0.05   # the spheres are in view


def test_unwritable_folder_is_an_error_before_any_work(small_scene, tmp_path):
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    with pytest.raises(RuntimeError, match="Cannot write to the output folder"):
        bpy.ops.lambert_bake.compare(directory=str(blocker / "inside"))
    assert not any(name.startswith("LambertBake") for name in small_scene[0].data.attributes.keys())


def test_empty_method_list(small_scene, tmp_path):
    settings = bpy.context.scene.lambert_bake
    settings.compare_methods_filled = True
    with pytest.raises(RuntimeError, match="The method list is empty"):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    assert not list(tmp_path.iterdir())


def test_invalid_table_size_in_the_list(small_scene, tmp_path):
    settings = bpy.context.scene.lambert_bake
    comparison_list = settings.compare_methods
    settings.compare_methods_filled = True
    for size in (201, 1):
        item = comparison_list.add()
        item.method, item.table_size = 'INTEGRATED', size
    with pytest.raises(RuntimeError, match=r"Method 2 of the list \(INTEGRATED 1\): Table size 1 is out of range"):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    assert not list(tmp_path.iterdir())


def test_nothing_selected_or_no_lights(small_scene, tmp_path):
    select_only()
    with pytest.raises(RuntimeError, match="No mesh selected"):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    select_only(*small_scene)
    for obj in bpy.data.objects:
        if obj.type == 'LIGHT':
            obj.hide_render = True
    with pytest.raises(RuntimeError, match="No lights"):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    assert not list(tmp_path.iterdir())


def test_a_failure_midway_leaves_nothing_half_written(small_scene, tmp_path, monkeypatch):
    calls = []

    def failing_render(scene, path):
        calls.append(path)
        if len(calls) == 3:
            raise RuntimeError("render failed")
        comparison_render(scene, path)

    comparison_render = run.render_to
    monkeypatch.setattr(run, 'render_to', failing_render)
    before = scene_state(bpy.context.scene)
    with pytest.raises(RuntimeError, match="render failed"):
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    assert not list(tmp_path.iterdir())
    assert scene_state(bpy.context.scene) == before


def test_default_relative_folder_needs_a_saved_file(small_scene):
    assert bpy.context.scene.lambert_bake.compare_directory == "//lambert_bake_compare"
    with pytest.raises(RuntimeError, match="needs a saved file"):
        bpy.ops.lambert_bake.compare()



def test_a_run_in_progress_is_hidden_and_says_it_is_incomplete(small_scene, tmp_path, monkeypatch):
    """Killed at any point, a run leaves no folder that looks finished."""
    seen = []

    def watching_render(scene, path):
        seen.append(sorted(entry.name for entry in tmp_path.iterdir()))
        comparison_render(scene, path)

    comparison_render = run.render_to
    monkeypatch.setattr(run, 'render_to', watching_render)
    folder, report = run_compare(tmp_path)
    assert seen and all(len(names) == 1 and names[0].startswith(".compare-") and names[0].endswith(".incomplete")
                        for names in seen)
    assert folder.name.startswith("compare-") and (folder / "report.json").exists()
    assert sorted(entry.name for entry in tmp_path.iterdir()) == [folder.name]


def test_a_disk_full_midway_leaves_the_meshes_as_they_were_and_says_so(small_scene, tmp_path, monkeypatch):
    """Blender's render writer only prints that it failed: the third render writes nothing."""
    from lambert_bake.engine.compare import files
    before = {sphere.name: sorted(a.name for a in sphere.data.attributes) for sphere in small_scene}
    renders = []

    def full_disk_render(scene, path):
        renders.append(path)
        if len(renders) < 3:
            comparison_render(scene, path)

    comparison_render = run.render_to
    monkeypatch.setattr(run, 'render_to', full_disk_render)
    monkeypatch.setattr(files.shutil, 'disk_usage', lambda folder: type('Usage', (), {'free': 4096})())
    with pytest.raises(RuntimeError, match="no space left on its device") as raised:
        bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    assert "read" not in str(raised.value)
    assert {sphere.name: sorted(a.name for a in sphere.data.attributes) for sphere in small_scene} == before
    assert not list(tmp_path.iterdir())
