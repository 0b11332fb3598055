# SPDX-License-Identifier: GPL-3.0-or-later
"""The command line, run in subprocesses on saved .blend files through the PyPI-bpy runner."""

import json
import os
import pathlib
import signal
import subprocess
import sys

import bpy
import numpy as np
import pytest

from conftest import REPO
from helpers import add_light, add_sphere, analytic_sun, cycles_vertices, read_colors, select_only

RUNNER = REPO / 'scripts' / 'lambert_bake.py'


def run(*arguments, timeout=600):
    # Started as from a shell: bpy sets $OCIO in this process's own C environment, which a
    # child would inherit (and announce on stdout at start-up); os.environ does not hold it.
    return subprocess.run([sys.executable, str(RUNNER), *map(str, arguments)], capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ))


def summary(done):
    """The JSON summary, read strictly: a bare NaN or Infinity is an error."""
    return json.loads(done.stdout, parse_constant=lambda constant: pytest.fail(f"{constant} in the summary"))


@pytest.fixture
def shot(scene, tmp_path):
    """A saved file: two spheres, a sun and a point light."""
    add_sphere("Left", location=(-1.5, 0.0, 0.0))
    add_sphere("Right", location=(1.5, 0.0, 0.0))
    add_light('SUN', "Sun", target=(0.0, 0.3, -1.0), energy=2.0)
    add_light('POINT', "Lamp", location=(0.0, -3.0, 2.0), energy=300.0)
    path = tmp_path / "shot.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def test_methods_lists_the_registry():
    done = run('methods', '--json')
    assert done.returncode == 0, done.stderr
    assert [row['identifier'] for row in summary(done)['methods']] == ['REFERENCE', 'SQRT_TABLE', 'INTEGRATED',
                                                                       'FAST_RSQRT']
    assert "eq. 5" in run('methods').stdout


@pytest.mark.parametrize('command', ['bake', 'compare', 'bench', 'methods'])
def test_every_subcommand_has_help(command):
    done = run(command, '--help')
    assert done.returncode == 0 and "usage: lambert_bake" in done.stdout


def test_bake_saves_and_the_reopened_file_holds_the_values(shot):
    done = run('bake', shot, '--lights', 'Sun', '--attribute', 'Baked', '--method', 'INTEGRATED',
               '--table-size', '201', '--no-shadows', '--save', '--json')
    assert done.returncode == 0, done.stderr
    report = summary(done)
    assert report['exit'] == 0 and report['command'] == 'bake'
    (record,) = report['files']
    assert sorted(record['objects']) == ["Left", "Right"] and record['lights'] == 1
    assert record['elements'] == 2 * 482 and record['saved'] == str(shot) and record['milliseconds'] > 0
    bpy.ops.wm.open_mainfile(filepath=str(shot))
    sun = bpy.data.objects["Sun"]
    direction = np.array(sun.matrix_world.to_3x3().col[2])
    for name in ("Left", "Right"):
        obj = bpy.data.objects[name]
        expected = cycles_vertices(obj, lambda _, normals, faces: analytic_sun(normals, direction, 2.0, faces=faces))[:, 0]
        np.testing.assert_allclose(read_colors(obj.data, "Baked")[:, 0], expected, rtol=0.004, atol=1e-6)


def test_save_as_and_objects(shot, tmp_path):
    target = tmp_path / "out.blend"
    done = run('bake', shot, '--objects', 'Right', '--save-as', target, '--quiet')
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""       # --quiet: nothing, not even Blender's own messages
    bpy.ops.wm.open_mainfile(filepath=str(target))
    assert "LambertBake" in bpy.data.objects["Right"].data.color_attributes
    assert "LambertBake" not in bpy.data.objects["Left"].data.color_attributes


def test_a_whole_scene_into_byte_alpha_normalized(shot):
    """The recipe: every mesh, the light's luminance into alpha of 8-bit colours, normalized."""
    done = run('bake', shot, '--objects', 'all', '--color-type', 'BYTE_COLOR', '--channel', 'A', '--normalize',
               '--blend-mode', 'MULTIPLY', '--attribute', 'Game', '--no-shadows', '--save', '--json')
    assert done.returncode == 0, done.stderr
    (record,) = summary(done)['files']
    assert sorted(record['objects']) == ["Left", "Right"] and record['clamped'] == 0
    bpy.ops.wm.open_mainfile(filepath=str(shot))
    alphas = [read_colors(bpy.data.objects[name].data, "Game") for name in ("Left", "Right")]
    assert max(values[:, 3].max() for values in alphas) == 1.0   # the brightest element, exactly
    for values in alphas:
        np.testing.assert_array_equal(values[:, :3], 1.0)        # a new attribute's white, kept
    assert 0.0 < record['normalization'] < 1.0


@pytest.mark.parametrize('arguments,message', [
    (['bake', 'missing.blend'], "no such file: missing.blend"),
    (['bake', '{shot}', '--objects', 'Nobody'], "unknown object(s): Nobody"),
    (['bake', '{shot}', '--lights', 'Lamp,Ghost'], "unknown light(s): Ghost"),
    (['bake', '{shot}', '--lights', 'Left'], "unknown light(s): Left"),
    (['bake', '{shot}', '--table-size', '1', '--method', 'SQRT_TABLE'], "Table size 1 is out of range"),
    (['compare', '{shot}', '--methods', 'REFERENCE,INTEGRATED:abc', '--out', '{tmp}'], "Bad method spec"),
    (['compare', '{shot}', '--methods', 'NOPE', '--out', '{tmp}'], "Unknown method 'NOPE'"),
    (['bake', '{shot}', '{shot}', '--save-as', '{tmp}/x.blend'], "--save-as takes one file"),
    (['bake', '--method', 'WRONG'], "invalid choice"),
    (['frobnicate'], "invalid choice"),
    (['bake', '{shot}', '--intensity', 'nan'], "The bake's intensity is not finite"),
    (['bake', '{shot}', '--intensity', '1e39'], "The bake's intensity is beyond 1e+30"),
    (['bake', '{shot}', '--ambient', '0,inf,0'], "The bake's ambient colour is not finite"),
    (['bake', '{shot}', '--threads', '-2'], "Threads must be 0 (every core) or more, not -2"),
    (['bake', '{shot}', '--world-samples', '0'], "World samples must be from 1 to 4,096, not 0"),
    (['bake', '{shot}', '--ao-distance', '-1'], "The AO distance must be 0 (the world's) or a positive"),
    (['bake', '{shot}', '--bake-type', 'NORMALS'], "invalid choice"),
    (['compare', '{shot}', '--methods', '', '--out', '{tmp}'], "The method list is empty"),
    (['bake', '{shot}', '--objects', 'Lamp'], "'Lamp' is a light, not a mesh"),
    (['bake', '{tmp}'], "is a directory, not a .blend file"),
])
def test_bad_input_exits_1_with_a_message(shot, tmp_path, arguments, message):
    done = run(*[argument.format(shot=shot, tmp=tmp_path) for argument in arguments])
    assert done.returncode == 1, (done.returncode, done.stderr)
    assert message in done.stderr


def test_no_lights_is_bad_input(scene, tmp_path):
    add_sphere()
    path = tmp_path / "dark.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    done = run('bake', path, '--json')
    assert done.returncode == 1 and "No lights" in done.stderr
    assert summary(done)['files'][0]['exit'] == 1


def test_a_world_lit_file_and_its_ambient_occlusion(scene, tmp_path):
    """No light, a world: the lighting bake takes the world's colour times strength, exactly
    on an open floor; the AO bake of the same floor is exactly 1 (nothing occludes it)."""
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=4, y_subdivisions=4, size=2.0)
    world = bpy.data.worlds.new("Sky")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    world.node_tree.nodes['Background'].inputs['Color'].default_value = (0.25, 0.5, 1.0, 1.0)
    bpy.context.scene.world = world
    path = tmp_path / "sky.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    done = run('bake', path, '--json', '--save', '--world-samples', '8')
    assert done.returncode == 0, done.stderr
    assert summary(done)['files'][0]['world'] == "Sky" and summary(done)['files'][0]['lights'] == 0
    done = run('bake', path, '--bake-type', 'ao', '--attribute', 'AO', '--ao-distance', '0.5', '--save')
    assert done.returncode == 0, done.stderr
    bpy.ops.wm.open_mainfile(filepath=str(path))
    mesh = bpy.data.objects["Grid"].data
    assert np.array_equal(read_colors(mesh, "LambertBake")[:, :3], np.broadcast_to([0.25, 0.5, 1.0], (25, 3)))
    assert np.array_equal(read_colors(mesh, "AO"), np.ones((25, 4), np.float32))


def test_a_broken_file_does_not_stop_the_batch(shot, tmp_path):
    copies = []
    for number in range(2):
        copy = tmp_path / f"shot{number}.blend"
        copy.write_bytes(shot.read_bytes())
        copies.append(copy)
    broken = tmp_path / "broken.blend"
    broken.write_bytes(b"BLENDER-not really a blend file" * 10)
    done = run('bake', copies[0], broken, copies[1], '--save', '--json')
    assert done.returncode == 2, done.stderr
    report = summary(done)
    assert [record['exit'] for record in report['files']] == [0, 2, 0]
    assert "1 failed: " in done.stderr and str(broken) in done.stderr
    for copy in copies:
        bpy.ops.wm.open_mainfile(filepath=str(copy))
        assert "LambertBake" in bpy.data.objects["Left"].data.color_attributes


def test_bench_prints_throughput():
    done = run('bench', '--vertices', '20000', '--json')
    assert done.returncode == 0, done.stderr
    results = summary(done)['results']
    assert len(results) == 8 and all(row['mvl_per_s'] > 0 for row in results)


@pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'), reason="comparing needs OpenImageIO")
def test_compare_writes_its_report(shot, tmp_path):
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location, camera.rotation_euler = (0.0, -8.0, 1.0), (1.45, 0.0, 0.0)
    scene.camera = camera
    bpy.ops.wm.save_as_mainfile(filepath=str(shot))
    done = run('compare', shot, '--methods', 'REFERENCE,INTEGRATED:21,INTEGRATED:2001', '--out', tmp_path / 'runs',
               '--save', '--json')
    assert done.returncode == 0, done.stderr
    (record,) = summary(done)['files']
    assert [entry['method'] for entry in record['methods']] == ['REFERENCE', 'INTEGRATED', 'INTEGRATED']
    report = json.loads(open(record['report']).read())
    assert report['methods'][1]['image_eq6_percent'] > report['methods'][2]['image_eq6_percent']
    bpy.ops.wm.open_mainfile(filepath=str(shot))
    assert "LambertBake_INTEGRATED_21" in bpy.data.objects["Left"].data.color_attributes
    assert len(bpy.context.scene.lambert_bake.compare_results) == 3


def test_a_file_saved_in_edit_mode_is_named_as_such(scene, tmp_path):
    sphere = add_sphere()
    add_light('SUN', "Sun")
    bpy.context.view_layer.objects.active = sphere
    sphere.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    path = tmp_path / "editing.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.object.mode_set(mode='OBJECT')
    done = run('bake', path)
    assert done.returncode == 1, done.stderr
    assert "Object 'Sphere' is in Edit Mode" in done.stderr and "modifiers" not in done.stderr


@pytest.mark.parametrize('arguments,message', [
    (['bake', '--frobnicate'], "unrecognized arguments: --frobnicate"),
    (['bake', '{shot}', '--ambient', '1,2'], "is not R,G,B"),
    (['compare', '{shot}', '--methods', 'INTEGRATED:abc', '--out', '{tmp}'], "Bad method spec"),
    (['bake', '{shot}', '{shot}', '--save-as', '{tmp}/x.blend'], "--save-as takes one file"),
    (['bench', '--vertices', '10000000000'], "--vertices must be from 1 to 100,000,000"),
    (['bench', '--threads', '-1'], "--threads must be 0 (every core) or more, not -1"),
])
def test_every_failure_prints_its_json_under_json(shot, tmp_path, arguments, message):
    done = run(*[argument.format(shot=shot, tmp=tmp_path) for argument in arguments], '--json')
    assert done.returncode == 1 and message in done.stderr and "Traceback" not in done.stderr
    document = summary(done)
    assert document['exit'] == 1 and message in document['error'] and document['command'] == arguments[0]


def test_objects_all_with_no_mesh_says_so(scene, tmp_path):
    add_light('SUN', "Sun")
    path = tmp_path / "empty.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    done = run('bake', path, '--objects', 'all')
    assert done.returncode == 1 and "no meshes in the view layer 'ViewLayer'" in done.stderr


def test_an_object_named_twice_is_baked_once(shot):
    done = run('bake', shot, '--objects', 'Left,Left', '--no-shadows', '--json')
    assert done.returncode == 0, done.stderr
    (record,) = summary(done)['files']
    assert record['objects'] == ['Left'] and not record['warnings']


@pytest.mark.parametrize('command', ['bake', 'compare'])
def test_an_object_of_another_scene_is_refused(shot, tmp_path, command):
    other = bpy.data.scenes.new("Other")
    stranger = add_sphere("Stranger")
    bpy.context.scene.collection.objects.unlink(stranger)
    other.collection.objects.link(stranger)
    bpy.ops.wm.save_as_mainfile(filepath=str(shot))
    done = run(command, shot, '--objects', 'Stranger', *(['--out', tmp_path] if command == 'compare' else []))
    assert done.returncode == 1 and "Object 'Stranger' is not in the view layer 'ViewLayer'" in done.stderr


def test_a_render_disabled_light_named_in_lights_is_named_in_the_message(shot):
    bpy.data.objects["Lamp"].hide_render = True
    bpy.ops.wm.save_as_mainfile(filepath=str(shot))
    done = run('bake', shot, '--lights', 'Lamp')
    assert done.returncode == 1 and "No lights (Light 'Lamp' gives no light in a render" in done.stderr


def test_an_unwritable_stderr_does_not_stop_the_bake(shot, tmp_path):
    unwritable = tmp_path / "stderr"
    unwritable.write_text("")
    with open(unwritable, 'rb') as read_only:   # writes to it fail
        done = subprocess.run([sys.executable, str(RUNNER), 'bake', str(shot), '--no-shadows', '--json'],
                              stdout=subprocess.PIPE, stderr=read_only, text=True, timeout=600, env=dict(os.environ))
    assert done.returncode == 0
    assert summary(done)['files'][0]['exit'] == 0


def test_a_file_saved_sculpting_with_dynamic_topology_is_refused_and_not_saved(scene, tmp_path):
    sphere = add_sphere()
    add_light('SUN', "Sun")
    select_only(sphere)
    bpy.ops.object.mode_set(mode='SCULPT')
    bpy.ops.sculpt.dynamic_topology_toggle()
    assert sphere.use_dynamic_topology_sculpting
    path = tmp_path / "sculpting.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.object.mode_set(mode='OBJECT')
    done = run('bake', path, '--save', '--json')
    assert done.returncode == 1 and "Sculpt Mode with Dynamic Topology" in done.stderr
    assert summary(done)['files'][0].get('saved') is None


def test_ctrl_c_stops_a_bake_with_exit_130_writing_and_saving_nothing(scene, tmp_path):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=300, y_subdivisions=300, size=10.0)
    add_light('SUN', "Sun", target=(0.0, 0.3, -1.0), energy=2.0)
    scene.world = bpy.data.worlds.new("Sky")
    path = tmp_path / "long.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    before = path.read_bytes()
    process = subprocess.Popen([sys.executable, str(RUNNER), 'bake', str(path), '--shadows', '--world-samples',
                                '4096', '--save', '--json'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=dict(os.environ))
    progress = next(line for line in process.stderr if "World light:" in line)   # casting the sky's rays
    assert progress.strip().endswith("%")
    process.send_signal(signal.SIGINT)
    stdout, _ = process.communicate(timeout=120)
    assert process.returncode == 130
    done = json.loads(stdout)
    assert done['cancelled'] and done['exit'] == 130 and done['files'][0]['exit'] == 130
    assert done['files'][0].get('saved') is None
    assert path.read_bytes() == before


def test_bake_starts_from_the_files_settings_unless_told_otherwise(shot):
    bpy.ops.wm.open_mainfile(filepath=str(shot))
    bpy.context.scene.lambert_bake.attribute_name = "Saved"
    bpy.context.scene.lambert_bake.color_type = 'BYTE_COLOR'
    bpy.ops.wm.save_mainfile()
    game_ready = ['--preset', "Game-ready 8-bit", '--defaults', '--attribute', "Game"]
    for options, name, color_type in (([], "Saved", 'BYTE_COLOR'), (['--attribute', "Given"], "Given", 'BYTE_COLOR'),
                                      (['--defaults'], "LambertBake", 'FLOAT_COLOR'), (game_ready, "Game", 'BYTE_COLOR')):
        done = run('bake', shot, '--save', '--json', *options)
        assert done.returncode == 0, done.stderr
        assert summary(done)['schema_version'] == 1 and not summary(done)['cancelled']
        bpy.ops.wm.open_mainfile(filepath=str(shot))
        attribute = bpy.data.objects['Left'].data.color_attributes[name]
        assert attribute.data_type == color_type, options
    done = run('bake', shot, '--preset', "Nonesuch")
    assert done.returncode == 1 and "no preset 'Nonesuch'" in done.stderr


def test_version_and_every_json_documents_schema():
    done = run('--version')
    assert done.returncode == 0 and done.stdout.strip() == "lambert_bake 0.1.0"
    for arguments in (['methods', '--json'], ['bench', '--vertices', '1000', '--json'], ['bake', '--bogus', '--json']):
        assert summary(run(*arguments))['schema_version'] == 1, arguments


def test_ctrl_c_gives_back_blenders_own_handler_and_a_second_one_interrupts(monkeypatch):
    """Under ``blender -b`` the SIGINT handler is Blender's (Python sees None): it is put back
    as the default, not as None, which Python refuses."""
    from lambert_bake import cli
    installed = []

    def install(signum, handler):
        installed.append(handler)
        return None
    monkeypatch.setattr(cli.signal, 'signal', install)
    with cli._interruptible() as asked:
        installed[0](signal.SIGINT, None)
        assert asked.is_set()
        with pytest.raises(KeyboardInterrupt):
            installed[0](signal.SIGINT, None)
    assert installed[-1] is signal.SIG_DFL


def test_a_preset_the_user_added_bakes_from_the_command_line_by_its_name(shot):
    from lambert_bake.engine import preset_file_name
    from lambert_bake.operators.presets import preset_folder
    bpy.ops.wm.open_mainfile(filepath=str(shot))
    settings = bpy.context.scene.lambert_bake
    settings.attribute_name, settings.color_type = "Previa", 'BYTE_COLOR'
    assert bpy.ops.lambert_bake.preset_add(name="Prévia") == {'FINISHED'}
    path = pathlib.Path(preset_folder(), preset_file_name("Prévia"))
    try:
        settings.property_unset('attribute_name')
        settings.property_unset('color_type')
        bpy.ops.wm.save_mainfile()
        done = run('bake', shot, '--preset', "Prévia", '--save')
        assert done.returncode == 0, done.stderr
        bpy.ops.wm.open_mainfile(filepath=str(shot))
        assert bpy.data.objects['Left'].data.color_attributes["Previa"].data_type == 'BYTE_COLOR'
    finally:
        path.unlink()


def test_ctrl_c_during_a_jobs_last_step_discards_what_it_wrote(tmp_path):
    """A comparison that ends while Ctrl+C comes has written its folder: the run removes it
    and says it was cancelled."""
    import shutil
    import threading
    import types
    from lambert_bake import cli
    from lambert_bake.engine import Job
    folder = tmp_path / "compare-run"
    asked = threading.Event()

    def steps():
        yield "Rendering", 0.9
        folder.mkdir()   # the last step writes the run's folder...
        asked.set()      # ... as Ctrl+C comes
        return folder, {}
    args = types.SimpleNamespace(interrupted=asked, quiet=True, json=False)
    with pytest.raises(cli.Cancelled):
        cli._run_job(Job(steps()), args, cli._Output(args), discard=lambda result: shutil.rmtree(result[0]))
    assert not folder.exists()
