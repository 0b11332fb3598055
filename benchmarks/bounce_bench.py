# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounced light and emissive surfaces against Cycles' Diffuse bake with its Direct and
Indirect passes (no Color pass, every sample taken), as much maximum bounces.

    python benchmarks/bounce_bench.py [cornell] [live] [sponza] [--json FILE]
        [--sponza-reference SAMPLES] [--sponza-rays 16,32,64]

- ``cornell``: the Cornell box (``scripts/cornell_box.py``, walls of 16 x 16 faces), its
  ceiling light an area light or an emissive panel, 1 and 4 bounces: our bake at the default
  64 rays, and Cycles at 16, 64 and 256 samples (16 and 64 on the box's 7 objects), each
  against Cycles at ``REFERENCE`` samples (another seed), on the 7 objects and joined.  Errors: the
  median ratio and the mean absolute error over the mean, every channel, over the elements
  above 1 % of the brightest (by a third Cycles bake).
- ``live``: the box with walls of 128 x 128 faces (about 100,000 vertices), one bounce, its
  area light (then a point light of its power) moving: live re-bakes per second, and the
  first bake's time; the area light again without bounces (its own shadows' rate).
- ``sponza``: the joined Crytek Sponza's face corners under a sun and a uniform sky, 2
  bounces: ours at 16, 32 and 64 rays (``--sponza-rays``) and the world bake alone (0
  bounces) at 64, Cycles at 1, 4 and 16 samples against Cycles at 64 samples
  (``--sponza-reference``) twice, of two seeds, averaged (half their difference: the
  reference's own error); Cycles' time at our error (our last row's); our error per element
  (``element_means``); our direct light and our bounced part apart against Cycles' (its
  direct bake, its bake less that).
"""

import argparse
import json
import math
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / 'scripts'), str(HERE)]
from addon_loader import load_lambert_bake  # noqa: E402

REFERENCE = 1024
CYCLES_SAMPLES = (16, 64, 256)
SPONZA_REFERENCE = 64
SPONZA_CYCLES = (1, 4, 16)
OUR_SAMPLES = (16, 32, 64)
SPONZA_SEEDS = (256, 777)   # the Sponza's reference: the mean of two bakes, whose difference says its noise


def cycles_bounced(objects, samples, bounces, domain='POINT', seed=None):
    """Seconds of Cycles' bake of direct and bounced diffuse light into "Cycles", and the
    values (n, 3) over ``objects``."""
    import bpy
    from shadow_bench import fresh_cycles_attribute, read_rgb
    cycles = bpy.context.scene.cycles
    cycles.samples, cycles.use_adaptive_sampling = samples, False
    cycles.seed = samples if seed is None else seed
    cycles.max_bounces = cycles.diffuse_bounces = bounces
    fresh_cycles_attribute(objects, domain)
    start = time.perf_counter()
    bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT', 'INDIRECT'}, target='VERTEX_COLORS')
    return time.perf_counter() - start, read_rgb(objects, "Cycles")


def accuracy(values, reference, judged):
    import numpy as np
    lit = judged & (reference > 0.0)
    return {'median_ratio': float(np.median(values[lit] / reference[lit])),
            'sum_ratio': float(values[judged].sum() / reference[judged].sum()),
            'error': float(np.abs(values - reference)[judged].mean() / reference[judged].mean())}


def ours(objects, samples, bounces, domain='POINT'):
    """Seconds of our first bake (every mesh read afresh) and its values."""
    import bpy
    from lambert_bake.engine import BakeSettings, bake
    from lambert_bake.engine.scene.geometry_cache import CACHE
    from scene_bench import select
    from shadow_bench import read_rgb
    select(objects)
    CACHE.clear()
    settings = BakeSettings(world_samples=samples, bounces=bounces, domain=domain)
    start = time.perf_counter()
    result = bake(bpy.context, settings, objects)
    return time.perf_counter() - start, read_rgb(objects, settings.attribute_name), result.warnings


def cycles_reference(objects, samples, bounces, domain, seeds=None):
    """Cycles' reference at ``samples``: seconds, the mean of a bake per seed of ``seeds``
    (default one, seeded by ``samples``), which elements are judged (above 1 % of the brightest
    in a bake of another seed), and the mean's own error: half the error between two seeds'
    bakes (noise of two bakes adds as their squares; None from one seed)."""
    bakes = [cycles_bounced(objects, samples, bounces, domain, seed) for seed in seeds or [samples]]
    selector = cycles_bounced(objects, 64, bounces, domain, seed=10_064)[1]
    judged = selector > 0.01 * selector.max()
    own = accuracy(bakes[0][1], bakes[1][1], judged)['error'] / 2 if len(bakes) == 2 else None
    return sum(seconds for seconds, _ in bakes), sum(values for _, values in bakes) / len(bakes), judged, own


def ladder(objects, bounces, counts, reference_samples, domain, baked, progress, reference_bake=None):
    """Cycles' reference (``cycles_reference``'s, or made here), selector and ladder on
    ``objects``, and ``baked`` (samples, seconds, values) rows of ours against the reference;
    with the reference's own error, each of our rows' error less it (errors as noise, adding
    as squares)."""
    from shadow_bench import at_equal_error
    reference_seconds, reference, judged, own = reference_bake or cycles_reference(
        objects, reference_samples, bounces, domain)
    if own is not None:
        progress(f"    the reference's own error (half that between its two seeds' bakes): {own:.2%}")
    cycles = []
    for samples in counts:
        seconds, values = cycles_bounced(objects, samples, bounces, domain)
        cycles.append({'samples': samples, 'seconds': seconds, **accuracy(values, reference, judged)})
        progress(f"    Cycles {samples:>4}: {seconds:7.2f} s, median {cycles[-1]['median_ratio']:.3f}, "
                 f"error {cycles[-1]['error']:.2%}")
    rows = [{'samples': samples, 'seconds': seconds, **accuracy(values, reference, judged)}
            for samples, seconds, values in baked]
    for row in rows:
        if own is not None:
            row['error_less_reference'] = math.sqrt(max(row['error'] ** 2 - own ** 2, 0.0))
        progress(f"    ours   {row['samples']:>4}: {row['seconds']:7.2f} s, median {row['median_ratio']:.3f}, "
                 f"sum {row['sum_ratio']:.3f}, error {row['error']:.2%}"
                 + (f" ({row['error_less_reference']:.2%} less the reference's)" if own is not None else ""))
    mine = rows[-1]
    samples, seconds, extrapolated = at_equal_error(mine['error'], cycles)
    progress(f"    at our error ({mine['error']:.2%}): Cycles {samples:.0f} samples, {seconds:.2f} s"
             f"{' (extrapolated)' if extrapolated else ''}: {seconds / mine['seconds']:.1f}x ours")
    return {'reference_samples': reference_samples, 'reference_seconds': reference_seconds,
            'reference_error': own, 'cycles': cycles,
            'ours': rows, 'equal_error_samples': samples, 'equal_error_seconds': seconds,
            'equal_error_extrapolated': extrapolated, 'speedup': seconds / mine['seconds']}


def fresh_box(light, cuts):
    import bpy
    from cornell_box import cornell_box
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    scene.render.engine, scene.cycles.device = 'CYCLES', 'CPU'
    return cornell_box(light, cuts)


def cornell(progress):
    from world_bench import joined
    figures = {}
    for light in ('AREA', 'EMISSIVE'):
        for bounces in (1, 4):
            progress(f"  Cornell box, {light.lower()} light, {bounces} bounce(s):")
            meshes, _ = fresh_box(light, 16)
            seconds, values, warnings = ours(meshes, 64, bounces)
            separate = ladder(meshes, bounces, CYCLES_SAMPLES[:2], REFERENCE, 'POINT', [(64, seconds, values)],
                              progress)
            box = joined(meshes)
            seconds, values, _ = ours(box, 64, bounces)
            figures[f"{light} {bounces}"] = {'separate': separate, 'warnings': [str(w) for w in warnings],
                                             'joined': ladder(box, bounces, CYCLES_SAMPLES, REFERENCE, 'POINT',
                                                              [(64, seconds, values)], progress)}
    return figures


def live(progress):
    rates = {kind: live_rate(kind, progress) for kind in ('AREA', 'POINT')}
    return {**rates, 'AREA without bounces': live_rate('AREA', progress, bounces=0)}


def live_rate(kind, progress, bounces=1):
    """Live re-bakes per second of the 100k-vertex box with ``bounces``, its ceiling light (an
    area light, or a point light of its power) moving round the ceiling."""
    import bpy
    from lambert_bake.engine import LIVE
    from lambert_bake.engine.bake import live as live_module
    meshes, light = fresh_box('AREA', 128)
    light.data.type = kind
    vertices = sum(len(mesh.data.vertices) for mesh in meshes)
    scene = bpy.context.scene
    scene.lambert_bake.bounces = bounces
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in meshes)
    bpy.context.view_layer.objects.active = meshes[0]
    start = time.perf_counter()
    assert bpy.ops.lambert_bake.live_toggle() == {'FINISHED'}
    first = time.perf_counter() - start
    times = []
    try:
        for step in range(8):
            light.location.x = 0.3 * math.sin(step)
            light.location.y = 0.3 * math.cos(step)
            bpy.context.evaluated_depsgraph_get()
            start = time.perf_counter()
            live_module.run_pending()
            times.append(time.perf_counter() - start)
    finally:
        LIVE.stop()
    times.sort()
    rate = 1.0 / times[len(times) // 2]
    progress(f"  live: {vertices:,} vertices, {bounces} bounce(s), the {kind.lower()} light moving: "
             f"first bake {first:.2f} s, {rate:.2f} re-bakes/s (median of {len(times)})")
    return {'vertices': vertices, 'first_bake_seconds': first, 'rebakes_per_second': rate,
            'rebake_seconds': times}


def sponza(progress, reference=SPONZA_REFERENCE, rays=OUR_SAMPLES):
    import bpy
    import world_bench
    from procedural_sky import uniform_world
    objects = world_bench.sponza()
    scene = bpy.context.scene
    uniform_world(scene, world_bench.SKY_COLOUR)
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.data.energy, sun.data.angle = 5.0, math.radians(1.0)
    sun.rotation_euler = (math.radians(30), math.radians(10), math.radians(40))
    scene.collection.objects.link(sun)
    mesh = world_bench.joined(objects)
    world_only, direct, _ = ours(mesh, 64, 0, 'CORNER')
    baked = []
    for samples in rays:
        seconds, values, _ = ours(mesh, samples, 2, 'CORNER')
        baked.append((samples, seconds, values))
        progress(f"  Sponza, 2 bounces, {samples} rays: {seconds:.2f} s")
    progress(f"  Sponza, the world and sun alone at 64 rays: {world_only:.2f} s; with 2 bounces "
             f"{baked[-1][1] / world_only:.2f}x that")
    cycles = cycles_reference(mesh, reference, 2, 'CORNER', seeds=SPONZA_SEEDS)
    figures = ladder(mesh, 2, SPONZA_CYCLES, reference, 'CORNER', baked, progress, cycles)
    by_element = accuracy(baked[-1][2], element_means(mesh, cycles[1]), cycles[2])
    progress(f"    ours per element (Cycles' corners of one vertex and normal averaged): median "
             f"{by_element['median_ratio']:.3f}, error {by_element['error']:.2%}")
    return {**figures, 'world_only_seconds': world_only, 'cost_ratio': baked[-1][1] / world_only,
            'per_element': by_element, **direct_and_bounced(mesh, reference, cycles, direct, baked[-1][2], progress)}


def element_means(objects, values):
    """Face-corner ``values`` (n, 3) averaged over the corners of one vertex and one normal, the
    element we bake once: Cycles bakes each corner at a point nudged into its own triangle, so
    at a vertex on a shadow's edge corners of one normal can be dark and fully lit."""
    import numpy as np
    keys = []
    for number, obj in enumerate(objects):
        mesh = obj.data
        vertices = np.empty(len(mesh.loops), np.int64)
        mesh.loops.foreach_get('vertex_index', vertices)
        normals = np.empty(len(mesh.loops) * 3, np.float32)
        mesh.corner_normals.foreach_get('vector', normals)
        keys.append(np.column_stack([np.full(len(vertices), number), vertices,
                                     np.round(normals.reshape(-1, 3) * 1e4).astype(np.int64)]))
    _, group, counts = np.unique(np.concatenate(keys), axis=0, return_inverse=True, return_counts=True)
    group = group.reshape(-1)
    sums = np.zeros((len(counts), 3))
    np.add.at(sums, group, values)
    return (sums / counts[:, None])[group]


def direct_and_bounced(mesh, samples, cycles, direct, values, progress):
    """Our direct bake and our bounced part (``values`` less ``direct``) against Cycles' direct
    light at ``samples`` and its bounced part (its ``cycles_reference`` less its direct), where
    it is above 2 % of its brightest."""
    _, total, judged, _ = cycles
    cycles_direct = cycles_bounced(mesh, samples, 0, 'CORNER')[1]
    bounced = total - cycles_direct
    figures = {'direct': accuracy(direct, cycles_direct, judged),
               'bounced': accuracy(values - direct, bounced, judged & (bounced > 0.02 * bounced.max()))}
    for part, row in figures.items():
        progress(f"    ours, the {part} light alone: median {row['median_ratio']:.3f}, sum {row['sum_ratio']:.3f}, "
                 f"error {row['error']:.2%}")
    return figures


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('parts', nargs='*', help="cornell, live, sponza (default: all)")
    parser.add_argument('--json', type=pathlib.Path)
    parser.add_argument('--sponza-reference', type=int, default=SPONZA_REFERENCE,
                        help="Cycles' samples for the Sponza's reference (about 5 minutes per 64)")
    parser.add_argument('--sponza-rays', default=','.join(map(str, OUR_SAMPLES)),
                        help="our rays on the Sponza, comma-separated, the last one judged")
    args = parser.parse_args()
    load_lambert_bake(register=True)
    rays = tuple(int(count) for count in args.sponza_rays.split(','))
    runs = {'cornell': cornell, 'live': live,
            'sponza': lambda progress: sponza(progress, args.sponza_reference, rays)}
    result = {}
    for part in args.parts or list(runs):
        if part not in runs:
            parser.error(f"unknown part {part!r}: choose from {', '.join(runs)}")
        result[part] = runs[part](lambda text: print(text, flush=True))
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))


if __name__ == '__main__':
    main()
