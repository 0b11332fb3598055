# SPDX-License-Identifier: GPL-3.0-or-later
"""The world's light and ambient occlusion against converged Cycles, on the Crytek Sponza.

- Three cases: a uniform sky, the procedural sky image with its sun (``procedural_sky``),
  and ambient occlusion within 300 units (3 m: the model is in centimetres).
- Cycles bakes the Sponza joined into one object (it prepares the scene again per baked
  object, so separate objects flatter us), in face corners: a reference at
  ``REFERENCE_SAMPLES``, and a ladder of sample counts, each timed and compared with the
  reference.  Face corners, as every figure since the model's normals, split at its creases,
  made a vertex bake by the averaged normal 18 % apart from Cycles' under a sky (a vertex is
  now its corners' mean, as Cycles bakes it: ``vertex_domain.py``).  Cycles takes about 1.5 s a sample here, so the reference
  is what this machine affords, not converged: its noise is estimated (below) and taken
  out of the errors in quadrature as well.  Its time on the 393 separate objects at 1
  sample is stated too.  The reference's own
  noise is estimated from the ladder's last bake (noise falls as one over the square root of
  the samples, so the reference's error is ``1 / sqrt(1 + REFERENCE_SAMPLES / last)`` of
  their difference) and stated beside every figure, which includes it.
- Lambert Bake at several sample counts on the same joined mesh, and at the same counts
  on the 393 separate objects' vertices (as artists have them; the default's
  time is the speed target): time (a first bake: Blender computes normals, the ray engine builds its tree)
  and accuracy.
- Cycles' time at Lambert Bake's error at the default samples, interpolated on the ladder.
- Memory: a 10M-vertex grid under a uniform sky at the default samples.
- The small scene of the tests (a floor grid with a cube standing over it) against Cycles
  at ``PLANE_REFERENCE`` samples, converged there, at every sample count of ours.

Errors are on the red channel: the median of the ratio to the reference, and the mean
absolute error over the mean, over the elements whose value exceeds 1 % of the maximum in
the Sponza's ``SELECTOR`` bake: another Cycles bake with its own seed.  Judged by the noisy
reference's own values, dim elements would be chosen where its noise happens to be high
(every choice a bias against whatever is compared with it): so the curtains, lit by less
than 1 % of the sky, looked 25 to 30 % darker than Cycles where their whole means agree.
The means per material (from the OBJ's ``usemtl``) are stated too.
"""

import math
import tempfile
import time

import bpy
import numpy as np

from lambert_bake.engine import BakeSettings, bake
from procedural_sky import image_world, uniform_world
from scene_bench import first_bake_memory, grid_mesh, select, timed
from shadow_bench import at_equal_error, first_bake, fresh_cycles_attribute, read_red, relative_error
from shared_data import SPONZA, data_directory, import_mesh_file

CYCLES_SAMPLES = (1, 4, 16, 64)
REFERENCE_SAMPLES = 256
SELECTOR = (64, 10_064)   # samples and seed of the bake that chooses the judged elements
OUR_SAMPLES = (16, 32, BakeSettings.world_samples)
PLANE_REFERENCE = 1024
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


def cycles_world(objects, samples, bake_type, domain='CORNER', seed=None):
    """Seconds of Cycles' bake of the world's direct light (DIFFUSE, DIRECT) or of AO into
    "Cycles" on ``domain``, and its red channel."""
    scene = bpy.context.scene
    scene.cycles.samples = samples
    scene.cycles.use_adaptive_sampling = False   # every sample taken: a reference's noise is its count's
    scene.cycles.seed = samples if seed is None else seed   # each count its own noise, not a prefix of another's
    fresh_cycles_attribute(objects, domain)
    options = {'pass_filter': {'DIRECT'}} if bake_type == 'DIFFUSE' else {}
    seconds = timed(lambda: bpy.ops.object.bake(type=bake_type, target='VERTEX_COLORS', **options))
    return seconds, read_red(objects, "Cycles")


def accuracy(values, reference, reference_noise=0.0, judged=None):
    """The median ratio, the ratio of the means, the error, and the error with the
    reference's noise taken out, on ``judged`` elements (``relative_error``'s default: by the
    reference)."""
    judged = reference > 0.01 * reference.max() if judged is None else judged
    error = relative_error(values, reference, judged)
    lit = judged & (reference > 0.0)   # a ratio needs a reference above 0
    return {'median_ratio': float(np.median(values[lit] / reference[lit])),
            'mean_ratio': float(values[judged].mean() / reference[judged].mean()), 'error': error,
            'error_less_noise': math.sqrt(max(error * error - reference_noise * reference_noise, 0.0))}


def settings_for(case, samples, domain='CORNER'):
    name = f"LambertBake {domain.title()}"
    if case == 'ao':
        return BakeSettings(bake_type='AO', world_samples=samples, ao_distance=AO_DISTANCE, domain=domain,
                            attribute_name=name)
    return BakeSettings(world_samples=samples, domain=domain, attribute_name=name)


def case_figures(case, rounds, progress):
    objects = sponza()
    bake_type = prepare_case(case)
    select(objects)
    separate = [{'samples': samples, 'seconds': first_bake(settings_for(case, samples, 'POINT'),
                                                           rounds if samples == BakeSettings.world_samples else 1)}
                for samples in OUR_SAMPLES]
    cycles_separate_ms = cycles_world(objects, 1, bake_type, 'POINT')[0] * 1000.0
    figures = joined_figures(case, objects, progress)
    separate_ms = next(row for row in separate if row['samples'] == BakeSettings.world_samples)['seconds'] * 1000.0
    progress(f"  world: {figures['label']}: {separate_ms / 1000.0:.2f} s on the separate objects")
    return {**figures, 'objects': len(objects), 'separate': separate, 'separate_ms': separate_ms,
            'cycles_separate_ms': cycles_separate_ms}


def prepare_case(case):
    """The case's world on the current scene; its Cycles bake type."""
    CASES[case][1](bpy.context.scene)
    if case == 'ao':
        bpy.context.scene.world.light_settings.distance = AO_DISTANCE
        return 'AO'
    return 'DIFFUSE'


def joined_figures(case, objects, progress):
    """The case on ``objects`` joined into one: ours and Cycles' ladder against the reference."""
    label, bake_type = CASES[case][0], 'AO' if case == 'ao' else 'DIFFUSE'
    mesh = joined(objects)
    baked = []
    for samples in OUR_SAMPLES:
        settings = settings_for(case, samples)
        select(mesh)
        seconds = first_bake(settings, 1)   # seconds each: more rounds would not change the picture
        baked.append((samples, seconds, read_red(mesh, settings.attribute_name)))
    reference_seconds, reference = cycles_world(mesh, REFERENCE_SAMPLES, bake_type)
    progress(f"  world: {label}: the Cycles reference done")
    selector_samples, selector_seed = SELECTOR
    selector = cycles_world(mesh, selector_samples, bake_type, seed=selector_seed)[1]
    judged = selector > 0.01 * selector.max()
    ladder = [(samples, *cycles_world(mesh, samples, bake_type)) for samples in CYCLES_SAMPLES]
    noise = relative_error(ladder[-1][2], reference, judged) / math.sqrt(1.0 + REFERENCE_SAMPLES / CYCLES_SAMPLES[-1])
    cycles = [{'samples': samples, 'seconds': seconds, **accuracy(values, reference, noise, judged)}
              for samples, seconds, values in ladder]
    ours = [{'samples': samples, 'seconds': seconds, **accuracy(values, reference, noise, judged)}
            for samples, seconds, values in baked]
    mine = next(row for row in ours if row['samples'] == BakeSettings.world_samples)
    samples, cycles_seconds, extrapolated = at_equal_error(mine['error'], cycles)
    progress(f"  world: {label} done: median ratio {mine['median_ratio']:.3f}, error {mine['error']:.2%} "
             f"({mine['error_less_noise']:.2%} less the reference's noise of {noise:.2%}), "
             f"{cycles_seconds / mine['seconds']:.1f}x Cycles at equal error")
    return {'label': label, 'corners': len(reference),
            'reference_samples': REFERENCE_SAMPLES, 'reference_ms': reference_seconds * 1000.0,
            'reference_noise': noise, 'judged_share': float(judged.mean()),
            'cycles': cycles, 'ours': ours, 'equal_error_samples': samples, 'equal_error_ms': cycles_seconds * 1000.0,
            'equal_error_extrapolated': extrapolated, 'speedup': cycles_seconds / mine['seconds'],
            'materials': material_means(corner_materials(mesh[0]), baked[-1][2], reference)}


def corner_materials(obj):
    """Each face corner's material name."""
    mesh = obj.data
    indices = np.empty(len(mesh.polygons), np.int64)
    mesh.polygons.foreach_get('material_index', indices)
    sizes = np.empty(len(mesh.polygons), np.int64)
    mesh.polygons.foreach_get('loop_total', sizes)
    names = np.array([slot.material.name if slot.material else "" for slot in obj.material_slots] or [""])
    return names[np.repeat(indices, sizes)]


def material_means(materials, values, reference):
    """Per material, the mean of ``values`` over the mean of ``reference`` (whole means: no
    element chosen by anyone's noise), and the reference's mean."""
    rows = {}
    for name in np.unique(materials):
        chosen = materials == name
        mean = float(reference[chosen].mean())
        rows[str(name)] = {'ratio': float(values[chosen].mean()) / mean if mean > 0.0 else math.nan,
                           'reference_mean': mean}
    return rows


def memory(vertices=10_000_000):
    """Peak temporary memory of a first bake of a ``vertices`` grid under a uniform sky."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    uniform_world(bpy.context.scene, SKY_COLOUR)
    select(grid_mesh("Grid", vertices))
    start = time.perf_counter()
    figures = first_bake_memory(BakeSettings())
    return {'vertices': vertices, 'seconds': time.perf_counter() - start, **figures}


def floor_and_cube():
    """The tests' stage: a 4 m floor of 625 vertices, a 1 m cube standing 0.1 m over it."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    scene.render.engine, scene.cycles.device = 'CYCLES', 'CPU'
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.6))
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=24, y_subdivisions=24, size=4.0)
    return [bpy.context.active_object]


def plane_figures():
    """Error per sample count on the floor under the cube, each case against Cycles at
    ``PLANE_REFERENCE`` samples, whose noise is estimated from a second seed."""
    rows = {}
    for case in CASES:
        floor = floor_and_cube()
        make_world = CASES[case][1] if case != 'image' else (lambda scene: image_world(scene, (0.3, 0.0, 1.2)))
        make_world(bpy.context.scene)
        bake_type = 'AO' if case == 'ao' else 'DIFFUSE'
        if case == 'ao':
            bpy.context.scene.world.light_settings.distance = 0.8
        reference = cycles_world(floor, PLANE_REFERENCE, bake_type, 'POINT')[1]
        other = cycles_world(floor, PLANE_REFERENCE + 1, bake_type, 'POINT')[1]   # another seed
        noise = relative_error(other, reference) / math.sqrt(2.0)
        ours = []
        for samples in OUR_SAMPLES:
            settings = BakeSettings(bake_type='AO' if case == 'ao' else 'LIGHTING', world_samples=samples,
                                    ao_distance=0.8, shadows=True)
            select(floor)
            bake(bpy.context, settings)
            ours.append({'samples': samples, **accuracy(read_red(floor, settings.attribute_name), reference, noise)})
        rows[case] = {'reference_noise': noise, 'ours': ours}
    return rows


def figures(rounds, with_cycles, quick, progress=print):
    """The section: one entry per case (with Cycles only) and the memory figure."""
    result = {}
    if with_cycles:
        result['plane'] = plane_figures()
        progress("  world: the floor under a cube done")
    if with_cycles and (data_directory() / SPONZA).exists():
        result['cases'] = {case: case_figures(case, rounds, progress) for case in CASES}
    result['memory'] = memory(100_000 if quick else 10_000_000)
    progress("  world: memory done")
    return result
