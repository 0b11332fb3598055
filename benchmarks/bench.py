# SPDX-License-Identifier: GPL-3.0-or-later
"""Lambert Bake's performance, measured side by side with every alternative in one run.

Usage: scripts/bench.sh [--out DIR] [--quick] [--no-cycles] [--only SECTION ...]
                        [--kernel-vertices N] [--rounds N]

1. Kernels: every method on N random vertices (1,000,000) with 1, 4 and 16 point or sun
   lights, float32, one thread and all threads, against a numpy floor (read positions and
   normals, write RGBA float32) timed in the same rounds; per-pass profiles.
2. End to end: the Crytek Sponza, the Stanford dragon and generated grids of 10k to 10M
   vertices: a first bake (Blender computes normals), a re-bake per method (geometry kept),
   Blender's own I/O floor, and the peak temporary memory of a first bake.
3. Alternatives on the Sponza: Cycles' DIFFUSE/DIRECT bake at 1 sample, and a per-vertex
   mathutils loop on a subset, extrapolated.
4. Shadows (``shadow_bench``): three hard lights on the Sponza against Cycles on its separate
   objects and joined, soft lights on the Stanford bunny against Cycles at equal error, and
   live relighting with shadows.
5. World light and ambient occlusion (``world_bench``): the Sponza under a uniform sky, a
   sky image with a sun, and AO, against converged Cycles at equal error; the temporary
   memory of a 10M-vertex world bake.
Prints a table and writes DIR/bench.md, DIR/bench.json and DIR/bench_scaling.png (default
DIR: out/bench).  --quick skips the 10M grid and Cycles and uses fewer rounds; --only runs
some sections (kernels, scenes, shadows, world).
"""

import os

for _variable in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_variable, '1')  # one BLAS thread: the kernels bring their own

import argparse  # noqa: E402
import pathlib  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent / 'scripts')]
from addon_loader import REPO, load_lambert_bake  # noqa: E402

TARGETS = [
    ("REFERENCE, 1 point light, 1 thread: >= 150 M vertex-lights/s",
     lambda r: _kernel(r, 'REFERENCE', 'POINT', 1, 1)['mvl_per_s'] >= 150),
    ("REFERENCE, 1 point light, 1 thread: within 2.5x of the floor",
     lambda r: _kernel(r, 'REFERENCE', 'POINT', 1, 1)['times_floor'] <= 2.5),
    ("REFERENCE, 1 sun, 1 thread: >= 300 M vertex-lights/s",
     lambda r: _kernel(r, 'REFERENCE', 'SUN', 1, 1)['mvl_per_s'] >= 300),
    ("Threads: >= 1.6x on all cores (REFERENCE, 16 point lights)",
     lambda r: _kernel(r, 'REFERENCE', 'POINT', 16, r['machine']['threads'])['thread_speedup'] >= 1.6),
    ("Sponza first bake within 1.5x of Blender's I/O floor",
     lambda r: _scene(r, "Crytek Sponza")['first_vs_floor'] <= 1.5),
    ("Sponza re-bake with 3 lights in 25 ms or less",
     lambda r: _scene(r, "Crytek Sponza")['rebake_ms']['REFERENCE'] <= 25),
    ("Live relighting >= 60 Hz on a 100k-vertex mesh with 3 lights",
     lambda r: _scene(r, "grid 100,000")['live_hz'] >= 60),
    ("Live relighting >= 30 Hz on the Sponza",
     lambda r: _scene(r, "Crytek Sponza")['live_hz'] >= 30),
    ("Blend and channel modes within 10 % of a plain re-bake (Sponza)",
     lambda r: max(_scene(r, "Crytek Sponza")['modes_ms'].values()) <= 1.1 * _scene(r, "Crytek Sponza")['modes_ms']['plain']),
    ("10M vertices: peak temporary memory <= 64 MB",
     lambda r: _scene(r, "grid 10,000,000")['temporary_mb'] <= 64),
    ("At least 1000x faster than Cycles at 1 sample (Sponza, first bake)",
     lambda r: r['alternatives']['cycles_vs_first_bake'] >= 1000),
    ("At least 100x faster than the mathutils loop (Sponza, first bake)",
     lambda r: r['alternatives']['loop_vs_first_bake'] >= 100),
    ("At least 100x faster than the mathutils loop (its computing part against the kernel)",
     lambda r: r['alternatives']['loop_compute_vs_kernel'] >= 100),
    ("INTEGRATED at or above REFERENCE (2001 entries, 1 point light, 1 thread)",
     lambda r: _kernel(r, 'INTEGRATED 2001', 'POINT', 1, 1)['mvl_per_s']
     >= _kernel(r, 'REFERENCE', 'POINT', 1, 1)['mvl_per_s']),
    ("Shadows: Sponza (393 objects), 3 hard lights, first bake within 0.5 s",
     lambda r: r['shadows']['sponza']['first_bake_ms'] <= 500),
    ("Shadows: at least 10x faster than Cycles at 1 sample on the Sponza joined into one object",
     lambda r: r['shadows']['sponza']['cycles_joined_ms'] / r['shadows']['sponza']['first_bake_ms'] >= 10),
    ("Shadows: hard lights at least 10x faster than Cycles at equal error (joined Sponza, face corners)",
     lambda r: r['shadows']['sponza']['joined']['speedup'] >= 10),
    ("Soft lights: at least 10x faster than Cycles at equal error, every light",
     lambda r: min(row['speedup'] for row in r['shadows']['soft']) >= 10),
    ("Live relighting with shadows >= 20 Hz on the 100k-vertex grid",
     lambda r: r['shadows']['live']["grid 100,000"] >= 20),
    ("Live relighting with shadows >= 10 Hz on the Sponza",
     lambda r: r['shadows']['live']["Crytek Sponza"] >= 10),
    ("World: the Sponza's world light at the default samples within 3 s (its 393 objects)",
     lambda r: r['world']['cases']['uniform']['separate_ms'] <= 3000),
    ("World: median ratio within 2 % of converged Cycles at the default samples, every case",
     lambda r: all(abs(_default(case)['median_ratio'] - 1.0) <= 0.02 for case in r['world']['cases'].values())),
    ("World: mean absolute error within 3 % of converged Cycles at the default samples, every case",
     lambda r: all(_default(case)['error'] <= 0.03 for case in r['world']['cases'].values())),
    ("World: ... the same with the reference's own noise taken out in quadrature",
     lambda r: all(_default(case)['error_less_noise'] <= 0.03 for case in r['world']['cases'].values())),
    ("World: at least 5x faster than Cycles at equal error, every case",
     lambda r: min(case['speedup'] for case in r['world']['cases'].values()) >= 5),
    ("World: 10M vertices at the default samples, temporary memory <= 256 MB",
     lambda r: r['world']['memory']['vertices'] == 10_000_000 and r['world']['memory']['temporary_mb'] <= 256),
]
SECTIONS = ('kernels', 'compiled', 'scenes', 'shadows', 'world')


def _kernel(report, method, kind, lights, threads):
    return next(row for row in report['kernels'] if row['method'] == method and row['kind'] == kind
                and row['lights'] == lights and row['threads'] == threads)


def _default(case):
    """A world case's row at the default samples."""
    from lambert_bake.engine import BakeSettings
    return next(row for row in case['ours'] if row['samples'] == BakeSettings.world_samples)


def _scene(report, name):
    return next(row for row in report['end_to_end'] if row['mesh'] == name)


def machine():
    import numpy as np
    from lambert_bake.engine.compare.reports import cpu_name
    from lambert_bake.kernels.shading import available_threads
    import bpy
    return {'cpu': cpu_name(), 'threads': available_threads(), 'python': platform.python_version(),
            'numpy': np.__version__, 'blender': bpy.app.version_string, 'system': platform.platform()}


def main(argv=None):
    parser = argparse.ArgumentParser(description="Lambert Bake performance")
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / 'bench')
    parser.add_argument('--quick', action='store_true')
    parser.add_argument('--no-cycles', action='store_true')
    parser.add_argument('--kernel-vertices', type=int, default=1_000_000)
    parser.add_argument('--rounds', type=int, default=None)
    parser.add_argument('--only', nargs='+', choices=SECTIONS, default=SECTIONS)
    args = parser.parse_args(argv)
    rounds = args.rounds or (3 if args.quick else 7)
    load_lambert_bake(register=True)
    import bench_report

    def progress(text):
        print(text, file=sys.stderr)
    report = {'machine': machine(), 'kernel_vertices': args.kernel_vertices, 'rounds': rounds}
    if 'kernels' in args.only:
        kernel_section(report, args.kernel_vertices, rounds, progress)
    if 'compiled' in args.only:
        import compiled_bench
        report['compiled'] = compiled_bench.figures(args.kernel_vertices, rounds, progress)
    if 'scenes' in args.only:
        scene_section(report, rounds, args.quick, args.quick or args.no_cycles, progress)
    if 'shadows' in args.only:
        import shadow_bench
        report['shadows'] = shadow_bench.figures(max(3, rounds // 2 + 1), not (args.quick or args.no_cycles),
                                                 progress)
    if 'world' in args.only:
        import world_bench
        report['world'] = world_bench.figures(3, not (args.quick or args.no_cycles), args.quick, progress)
    report['targets'] = [(text, _judge(check, report)) for text, check in TARGETS]
    args.out.mkdir(parents=True, exist_ok=True)
    bench_report.write(report, args.out)
    print(bench_report.markdown(report))
    print(f"\nWritten: {args.out / 'bench.md'}, {args.out / 'bench.json'}, {args.out / 'bench_scaling.png'}",
          file=sys.stderr)


def kernel_section(report, vertices, rounds, progress):
    import kernel_bench
    progress(f"Kernels on {vertices:,} vertices, {rounds} rounds")
    report['kernels'] = kernel_bench.kernel_figures(vertices, rounds, progress=progress)
    report['profiles'] = kernel_bench.pass_profiles(vertices)


def scene_section(report, rounds, quick, skip_cycles, progress):
    import scene_bench
    report['end_to_end'] = []
    for name, builder in scene_bench.scenes():
        if quick and name == "grid 10,000,000":
            continue
        row, objects = scene_bench.end_to_end(name, builder, max(3, rounds // 2 + 1), progress=progress)
        report['end_to_end'].append(row)
        if name == "Crytek Sponza" and 'kernels' in report:
            # Three lights, at the speed the kernel has with four point lights on one thread.
            kernel_us = 3 / _kernel(report, 'REFERENCE', 'POINT', 4, 1)['mvl_per_s']
            report['alternatives'] = alternatives(scene_bench, objects, row, kernel_us, skip_cycles)


def _judge(check, report):
    try:
        return 'met' if check(report) else 'missed'
    except (KeyError, StopIteration, ValueError):
        return 'not measured'


def alternatives(scene_bench, objects, sponza, kernel_us_per_vertex, skip_cycles):
    """Cycles and the mathutils loop on the Sponza; ``kernel_us_per_vertex`` is what the
    REFERENCE kernel takes for the same three lights, against the loop's computing part."""
    import bpy
    lights = [obj for obj in bpy.context.scene.objects if obj.type == 'LIGHT']
    computing, writing, done = scene_bench.mathutils_loop(objects, lights, 20_000)
    loop_ms = (computing + writing) * sponza['vertices'] * 1000.0
    result = {'loop_compute_us_per_vertex': computing * 1e6, 'loop_write_us_per_vertex': writing * 1e6,
              'loop_vertices_run': done, 'loop_sponza_ms': loop_ms,
              'loop_vs_first_bake': loop_ms / sponza['first_bake_ms'],
              'loop_vs_rebake': loop_ms / sponza['rebake_ms']['REFERENCE'],
              'loop_compute_vs_kernel': computing * 1e6 / kernel_us_per_vertex}
    if not skip_cycles:
        print("  Cycles at 1 sample on the Sponza (a minute or more)", file=sys.stderr)
        cycles_ms = scene_bench.cycles_bake(objects) * 1000.0
        result.update(cycles_ms=cycles_ms, cycles_vs_first_bake=cycles_ms / sponza['first_bake_ms'],
                      cycles_vs_rebake=cycles_ms / sponza['rebake_ms']['REFERENCE'])
    return result


if __name__ == '__main__':
    main()
