# SPDX-License-Identifier: GPL-3.0-or-later
"""Long work as jobs: a bake, Bake All and a comparison cancelled at every one of their
steps leave the file as it was (every attribute's values bit for bit, the active and render
colors, every datablock); no step casts more than one batch of rays."""

import hashlib

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, read_colors, select_only
from lambert_bake.engine import BakeSettings, Job, bake_steps, compare_steps, view_layer_meshes
from lambert_bake.engine.rays import raycast
from lambert_bake.kernels.rays import RAY_BATCH
from lambert_bake.kernels.methods import MethodSpec

DATA = ('objects', 'meshes', 'node_groups', 'scenes', 'images', 'worlds', 'cameras', 'collections', 'lights',
        'materials', 'texts')


def snapshot():
    """Everything of the file a bake or a comparison may touch: each mesh's attributes and
    their values, the active and render colors, every datablock's name, the render settings a
    comparison's renders use, the camera, the selection and the active object."""
    state = {kind: sorted(block.name_full for block in getattr(bpy.data, kind)) for kind in DATA}
    scene, layer = bpy.context.scene, bpy.context.view_layer
    render = scene.render
    state['scene'] = (scene.camera and scene.camera.name, render.engine, render.resolution_x, render.resolution_y,
                      render.filepath, scene.display.shading.color_type, scene.frame_current)
    state['selection'] = (sorted(obj.name for obj in layer.objects if obj.select_get()),
                          layer.objects.active and layer.objects.active.name)
    for mesh in bpy.data.meshes:
        state[mesh.name] = (mesh.color_attributes.active_color_name, mesh.color_attributes.default_color_name)
        for attribute in mesh.attributes:
            if attribute.data_type in ('FLOAT_COLOR', 'BYTE_COLOR'):
                values = hashlib.sha1(read_colors(mesh, attribute.name).tobytes()).hexdigest()
                state[mesh.name, attribute.name] = (attribute.data_type, attribute.domain, values)
            else:
                state[mesh.name, attribute.name] = (attribute.data_type, attribute.domain)
    return state


@pytest.fixture
def lit_scene(scene):
    """A sphere over a floor, a point light and a soft sun, and a world: shadows, soft
    samples and world rays, in several steps; the floor holds colours of its own."""
    sphere = add_sphere(location=(0.0, 0.0, 1.2))
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=120, y_subdivisions=120, size=8.0)
    floor = bpy.context.active_object
    painted = floor.data.color_attributes.new("LambertBake", 'FLOAT_COLOR', 'POINT')
    painted.data.foreach_set('color', np.random.default_rng(1).random(len(floor.data.vertices) * 4, np.float32))
    add_light('POINT', location=(2.0, -1.0, 4.0), energy=500.0)
    add_light('SUN', target=(0.2, 0.1, -1.0), energy=2.0, angle=0.2)
    scene.world = bpy.data.worlds.new("Sky")
    scene.world.color = (0.2, 0.3, 0.5)
    scene.lambert_bake.shadows = True
    select_only(sphere, floor)
    return sphere, floor


def steps_of(make_job):
    """The steps of a job made by ``make_job`` after one has run: the first finds where the
    rays start off the meshes, and later ones keep that."""
    make_job().run()
    job, count = make_job(), 0
    while job.step():
        count += 1
    return count


def cancelled_at_every_step(make_job, count):
    """For each of a job's ``count`` steps (and before the first), a new job cancelled
    there: the file must be as before every time, and no temporary datablock left."""
    before = snapshot()
    for stop in range(count + 1):
        job = make_job()
        for _ in range(stop):
            assert job.step()
        job.cancel()
        assert job.cancelled and not job.step()
        assert snapshot() == before, f"changed after a cancel at step {stop} of {count}"
        assert not raycast.leftovers()
    make_job().run()
    assert snapshot() != before   # run to its end, the same job does change the file


def bake_job(objects=None, **options):
    settings = BakeSettings(**{'shadows': True, 'world': True, 'world_samples': 16, 'shadow_samples': 8, **options})
    return Job(bake_steps(bpy.context, settings, objects, short_steps=True))


@pytest.mark.parametrize('attribute', ["LambertBake", "New"])   # blended into the floor's colours, or created
def test_a_bake_cancelled_at_any_step_changes_nothing(lit_scene, attribute):
    count = steps_of(lambda: bake_job(attribute_name="Counting"))
    assert count >= 5   # reading, three passes of rays (two lights, the world), shading, writing
    cancelled_at_every_step(lambda: bake_job(attribute_name=attribute, blend_mode='MULTIPLY'), count)


def test_bake_all_cancelled_at_any_step_changes_nothing(lit_scene):
    everything = view_layer_meshes(bpy.context.view_layer)
    count = steps_of(lambda: bake_job(everything, bake_type='AO', attribute_name="Counting"))
    assert count >= 3
    cancelled_at_every_step(lambda: bake_job(everything, bake_type='AO', attribute_name="Occlusion"), count)


@pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'), reason="comparing needs OpenImageIO")
def test_a_comparison_cancelled_at_any_step_changes_nothing_and_writes_no_folder(lit_scene, tmp_path):
    sphere, floor = lit_scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(camera)
    camera.location, camera.rotation_euler = (0.0, -9.0, 4.0), (1.2, 0.0, 0.0)
    bpy.context.scene.camera = camera
    specs = [MethodSpec('REFERENCE'), MethodSpec('INTEGRATED', 21)]
    settings = BakeSettings(world=False, shadow_samples=4)
    count = steps_of(lambda: Job(compare_steps(bpy.context, settings, specs, str(tmp_path / "first"), runs=1)))
    assert count >= 5
    for obj in (sphere, floor):   # the first comparison's attribute, changed by the user since
        colors = obj.data.color_attributes["LambertBake_REFERENCE"]
        colors.data.foreach_set('color', np.full(len(colors.data) * 4, 0.25, np.float32))
    runs = tmp_path / "runs"
    runs.mkdir()
    cancelled_at_every_step(lambda: Job(compare_steps(bpy.context, settings, specs, str(runs), runs=1)), count)
    assert len(list(runs.iterdir())) == 1   # only the full run's folder: the cancelled ones removed theirs
    # A run in the other domain overwrites the earlier attributes: cancelled, it makes them again as they were.
    corners = BakeSettings(world=False, shadow_samples=4, domain='CORNER', overwrite=True)
    cancelled_at_every_step(lambda: Job(compare_steps(bpy.context, corners, specs, str(runs), runs=1)), count)


def test_a_big_casters_ray_trees_are_built_a_step_each_and_cast_as_one_tree(lit_scene, monkeypatch):
    sphere, floor = lit_scene
    bake_job(attribute_name="One tree").run()
    # The floor and the sphere gathered into one caster of 29,760 triangles: three slabs.
    monkeypatch.setattr(raycast, 'TREE_TRIANGLES', 10_000)
    job = bake_job(attribute_name="Slabs")
    statuses = []
    while job.step():
        statuses.append(job.status[0])
    assert statuses.count("Building the ray tree") == 3 + 1   # before each slab's tree, and after the last
    for obj in lit_scene:
        np.testing.assert_array_equal(read_colors(obj.data, "Slabs"), read_colors(obj.data, "One tree"))
    cancelled_at_every_step(lambda: bake_job(attribute_name="LambertBake"), len(statuses))


def test_no_step_casts_more_than_one_batch_of_rays(lit_scene, monkeypatch):
    cast = raycast.RayEngine.cast
    counted = []

    def counting(engine, origins, directions, lengths):
        counted[-1] += len(origins)
        return cast(engine, origins, directions, lengths)
    monkeypatch.setattr(raycast.RayEngine, 'cast', counting)
    job = Job(bake_steps(bpy.context, BakeSettings(shadows=True, world=True, world_samples=256, shadow_samples=64,
                                                   attribute_name="Stepped")))
    counted.append(0)
    fractions = []
    while job.step():
        fractions.append(job.status[1])
        counted.append(0)
    assert sum(counted) > 4 * RAY_BATCH   # a bake of several batches
    assert max(counted) <= RAY_BATCH
    assert fractions == sorted(fractions) and 0.0 <= fractions[0] and fractions[-1] < 1.0   # progress only grows
