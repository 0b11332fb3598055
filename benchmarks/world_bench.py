# SPDX-License-Identifier: GPL-3.0-or-later
"""The world's light and ambient occlusion against converged Cycles, on the Crytek Sponza.

- Three cases: a uniform sky, the procedural sky image with its sun (``procedural_sky``),
  and ambient occlusion within 300 units (3 m: the model is in centimetres).
- Cycles bakes the Sponza joined into one object (it prepares the scene again per baked
  object, so separate objects flatter us), in face corners: a reference at
  ``REFERENCE_SAMPLES``, and a ladder of sample counts, each timed and compared with the
  reference.  Face corners, because the model is flat-shaded: Cycles lights each corner by
  its face and averages a vertex's corners, while a vertex bake lights the vertex by its
  averaged normal, which the sky (unlike a point light) does not forgive at creases.  Its
  time on the 393 separate objects at 1 sample is stated too.  The reference's own
  noise is estimated from the ladder's last bake (noise falls as one over the square root of
  the samples, so the reference's error is ``1 / sqrt(1 + REFERENCE_SAMPLES / last)`` of
  their difference) and stated beside every figure, which includes it.
- Lambert Bake at several sample counts on the same joined mesh's corners, and at the
  same counts on the 393 separate objects' vertices (as artists have them; the default's
  time is the speed target): time (a first bake: Blender computes normals, the ray engine builds its tree)
  and accuracy.
- Cycles' time at Lambert Bake's error at the default samples, interpolated on the ladder.
- Memory: a 10M-vertex grid under a uniform sky at the default samples.

Errors are on the red channel over the vertices whose reference exceeds 1 % of its
maximum: the median of the ratio to the reference, and the mean absolute error over the mean.
"""

import math
import tempfile
import time

import bpy
import numpy as np

from lambert_bake.operators.baking import BakeSettings, bake
from procedural_sky import image_world, uniform_world
from scene_bench import first_bake_memory, grid_mesh, select, timed
from shadow_bench import at_equal_error, first_bake, read_red, relative_error
from shared_data import SPONZA, data_directory, import_mesh_file

CYCLES_SAMPLES = (1, 4, 16, 64, 256)
REFERENCE_SAMPLES = 1024
OUR_SAMPLES = (16, 32, BakeSettings.world_samples, 128, 256)
AO_DISTANCE = 300.0
SKY_COLOUR = (0.4, 0.6, 1.0)
CASES = {
    'uniform': ("uniform sky", lambda scene: uniform_world(scene, SKY_COLOUR)),
    'image': ("sky image with a sun", lambda scene: image_world(scene, (0.0, 0.0, 0.5), 1.0, sun=1000.0)),
    'ao': ("ambient occlusion, 3 m", lambda scene: uniform_world(scene, SKY_COLOUR)),
}


def sponza():
    """An empty file with the Sponza's objects, Cycles on the CPU."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    scene.render.engine, scene.cycles.device = 'CYCLES', 'CPU'
    return import_mesh_file(data_directory() / SPONZA, tempfile.mkdtemp())


def joined(objects):
    select(objects)
    bpy.ops.object.join()
    return [bpy.context.active_object]


def cycles_world(objects, samples, bake_type, domain='CORNER'):
    """Seconds of Cycles' bake of the world's direct light (DIFFUSE, DIRECT) or of AO into
    "Cycles" on ``domain``, and its red channel."""
    scene = bpy.context.scene
    scene.cycles.samples = samples
    for obj in objects:
        colors = obj.data.color_attributes
        if "Cycles" in colors:
            colors.remove(colors["Cycles"])
        colors.active_color = colors.new("Cycles", 'FLOAT_COLOR', domain)
    select(objects)
    options = {'pass_filter': {'DIRECT'}} if bake_type == 'DIFFUSE' else {}
    seconds = timed(lambda: bpy.ops.object.bake(type=bake_type, target='VERTEX_COLORS', **options))
    return seconds, read_red(objects, "Cycles")


def accuracy(values, reference):
    judged = reference > 0.01 * reference.max()
    return {'median_ratio': float(np.median(values[judged] / reference[judged])),
            'error': relative_error(values, reference)}


def settings_for(case, samples, domain='CORNER'):
    if case == 'ao':
        return BakeSettings(bake_type='AO', world_samples=samples, ao_distance=AO_DISTANCE, domain=domain)
    return BakeSettings(world_samples=samples, domain=domain)


def case_figures(case, rounds, progress):
    label, make_world = CASES[case]
    objects = sponza()
    make_world(bpy.context.scene)
    bake_type = 'AO' if case == 'ao' else 'DIFFUSE'
    if case == 'ao':
        bpy.context.scene.world.light_settings.distance = AO_DISTANCE
    select(objects)
    separate = [{'samples': samples, 'seconds': first_bake(settings_for(case, samples, 'POINT'), rounds)}
                for samples in OUR_SAMPLES]
    cycles_separate_ms = cycles_world(objects, 1, bake_type, 'POINT')[0] * 1000.0
    mesh = joined(objects)
    reference_seconds, reference = cycles_world(mesh, REFERENCE_SAMPLES, bake_type)
    progress(f"  world: {label}: the Cycles reference done")
    cycles = []
    for samples in CYCLES_SAMPLES:
        seconds, values = cycles_world(mesh, samples, bake_type)
        cycles.append({'samples': samples, 'seconds': seconds, **accuracy(values, reference)})
        last = values
    difference = relative_error(last, reference)
    ours = []
    for samples in OUR_SAMPLES:
        settings = settings_for(case, samples)
        select(mesh)
        seconds = first_bake(settings, 1)   # seconds each: more rounds would not change the picture
        ours.append({'samples': samples, 'seconds': seconds,
                     **accuracy(read_red(mesh, settings.attribute_name), reference)})
    mine = next(row for row in ours if row['samples'] == BakeSettings.world_samples)
    samples, cycles_seconds, extrapolated = at_equal_error(mine['error'], cycles)
    progress(f"  world: {label} done")
    separate_ms = next(row for row in separate if row['samples'] == BakeSettings.world_samples)['seconds'] * 1000.0
    return {'label': label, 'corners': len(reference), 'objects': len(objects), 'separate': separate,
            'separate_ms': separate_ms,
            'cycles_separate_ms': cycles_separate_ms,
            'reference_samples': REFERENCE_SAMPLES, 'reference_ms': reference_seconds * 1000.0,
            'reference_noise': difference / math.sqrt(1.0 + REFERENCE_SAMPLES / CYCLES_SAMPLES[-1]),
            'cycles': cycles, 'ours': ours, 'equal_error_samples': samples, 'equal_error_ms': cycles_seconds * 1000.0,
            'equal_error_extrapolated': extrapolated, 'speedup': cycles_seconds / mine['seconds']}


def memory(vertices=10_000_000):
    """Peak temporary memory of a first bake of a ``vertices`` grid under a uniform sky."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    uniform_world(bpy.context.scene, SKY_COLOUR)
    select(grid_mesh("Grid", vertices))
    start = time.perf_counter()
    figures = first_bake_memory(BakeSettings())
    return {'vertices': vertices, 'seconds': time.perf_counter() - start, **figures}


def figures(rounds, with_cycles, quick, progress=print):
    """The section: one entry per case (with Cycles only) and the memory figure."""
    result = {}
    if with_cycles and (data_directory() / SPONZA).exists():
        result['cases'] = {case: case_figures(case, rounds, progress) for case in CASES}
    result['memory'] = memory(100_000 if quick else 10_000_000)
    progress("  world: memory done")
    return result
