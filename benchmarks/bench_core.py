# SPDX-License-Identifier: GPL-3.0-or-later
"""Core speed figures: kernel throughput per method, and the Crytek Sponza bake against
Blender's own I/O floor measured in the same run.

Usage: scripts/bench.sh [--vertices N] [--repeats N] [--no-sponza]

Kernels: N random vertices (1,000,000 by default), one point light, float32, one thread;
million vertex-lights per second from the median of the runs.
Sponza: the whole model (393 objects) with 3 lights.  The bake (read, compute, write)
and the floor (read positions and normals once, write one float color attribute, tag
the mesh, for every object) alternate, so both pay the same normal recomputation
that a write causes.
"""

import os

for _variable in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[_variable] = '1'

import argparse  # noqa: E402
import pathlib  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / 'scripts'))
from addon_loader import load_lambert_bake  # noqa: E402

KERNEL_CASES = [('REFERENCE', None)] + [(method, size) for method in ('SQRT_TABLE', 'INTEGRATED')
                                        for size in (21, 201, 2001)]


def median_seconds(function, repeats):
    function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def random_vertices(count, seed=1):
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(3, count))
    normals /= np.linalg.norm(normals, axis=0)
    positions = rng.uniform(-1.0, 1.0, size=(3, count))
    return positions.astype(np.float32), normals.astype(np.float32)


def kernel_figures(count, repeats):
    from lambert_bake.kernels.lights import Light
    from lambert_bake.kernels.methods import build_kernel
    from lambert_bake.kernels.shading import Shader
    positions, normals = random_vertices(count)
    out = np.empty((count, 4), np.float32)
    lights = [Light("Point", 'POINT', (100.0, 100.0, 100.0), (3.0, 2.0, 4.0))]
    rows = []
    for method, size in KERNEL_CASES:
        shader = Shader(build_kernel(method, size or 2001), lights)
        seconds = median_seconds(lambda: shader.shade(positions, normals, out), repeats)
        rows.append((method, size, seconds * 1000.0, count * len(lights) / seconds / 1e6))
    return rows


def sponza_figures(repeats):
    import bpy
    from shared_data import SPONZA, data_directory, import_mesh_file
    from lambert_bake.operators.options import BakeSettings
    from lambert_bake.operators.pipeline import bake
    path = data_directory() / SPONZA
    if not path.exists():
        return None
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    objects = import_mesh_file(path, tempfile.mkdtemp())
    for kind, location, energy in (('POINT', (0.0, 0.0, 400.0), 2.0e7), ('SUN', (0.0, 0.0, 0.0), 3.0),
                                   ('SPOT', (-900.0, 300.0, 600.0), 5.0e7)):
        light = bpy.data.objects.new(kind, bpy.data.lights.new(kind, kind))
        light.data.energy = energy
        light.location = location
        bpy.context.scene.collection.objects.link(light)
    for obj in objects:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = objects[0]
    settings = BakeSettings()

    def floor():
        depsgraph = bpy.context.evaluated_depsgraph_get()
        for obj in objects:
            mesh = obj.evaluated_get(depsgraph).data
            count = len(mesh.vertices)
            positions = np.empty(count * 3, np.float32)
            mesh.attributes['position'].data.foreach_get('vector', positions)
            normals = np.empty(count * 3, np.float32)
            mesh.vertex_normals.foreach_get('vector', normals)
            colors = obj.data.color_attributes.get("Floor") or obj.data.color_attributes.new(
                "Floor", 'FLOAT_COLOR', 'POINT')
            colors.data.foreach_set('color', np.ones(count * 4, np.float32))
            obj.data.update()

    def one_bake():
        bake(bpy.context, settings)

    floor()
    one_bake()
    floors, bakes = [], []
    for _ in range(repeats):
        floors.append(_timed(floor))
        bakes.append(_timed(one_bake))
    operator = _timed(lambda: bpy.ops.lambert_bake.bake())
    return {'objects': len(objects), 'vertices': sum(len(obj.data.vertices) for obj in objects),
            'lights': 3, 'bake_ms': statistics.median(bakes) * 1000.0,
            'floor_ms': statistics.median(floors) * 1000.0, 'operator_ms': operator * 1000.0}


def _timed(function):
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description="Lambert Bake core speed figures")
    parser.add_argument('--vertices', type=int, default=1_000_000)
    parser.add_argument('--repeats', type=int, default=15)
    parser.add_argument('--no-sponza', action='store_true')
    args = parser.parse_args(argv)
    load_lambert_bake(register=not args.no_sponza)

    print(f"Kernels: {args.vertices:,} random vertices, 1 point light, float32, one thread "
          f"(median of {args.repeats})")
    print(f"{'method':<12} {'table':>6} {'ms':>8} {'M vertex-lights/s':>18}")
    rows = kernel_figures(args.vertices, args.repeats)
    for method, size, milliseconds, rate in rows:
        print(f"{method:<12} {size or '-':>6} {milliseconds:>8.2f} {rate:>18.1f}")
    reference = rows[0][3]
    print(f"REFERENCE target: 100 M vertex-lights/s or more: {'met' if reference >= 100 else 'MISSED'}")

    if not args.no_sponza:
        sponza = sponza_figures(max(5, args.repeats // 2))
        if sponza is None:
            print("Sponza: ../shared/data is absent, skipped")
            return
        ratio = sponza['bake_ms'] / sponza['floor_ms']
        print(f"\nCrytek Sponza: {sponza['objects']} objects, {sponza['vertices']:,} vertices, "
              f"{sponza['lights']} lights")
        print(f"  bake (read, compute, write)  {sponza['bake_ms']:8.1f} ms")
        print(f"  Blender's I/O floor          {sponza['floor_ms']:8.1f} ms")
        print(f"  ratio                        {ratio:8.2f} x  (target 1.5 x or less: "
              f"{'met' if ratio <= 1.5 else 'MISSED'})")
        print(f"  through bpy.ops (one run)    {sponza['operator_ms']:8.1f} ms")


if __name__ == '__main__':
    main()
