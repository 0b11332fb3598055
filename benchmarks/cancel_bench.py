# SPDX-License-Identifier: GPL-3.0-or-later
"""How soon Esc stops a long bake: a 2M-vertex terrain lit by a sun and a world, with shadows.

    python benchmarks/cancel_bench.py [--vertices N]

A modal bake looks at its events between runs of ``STEP_SECONDS`` of steps, so Esc waits at
most for that run and the step under way, then ``cancel()``.  Prints each step's time (the
largest is the wait: the step that reads the mesh and lets Blender build the casters' ray
tree, which no step can split; then each batch of rays), the cancel's time, that worst
case, and that the file is unchanged.
"""

import argparse
import pathlib
import statistics
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / 'scripts')]
from addon_loader import load_lambert_bake  # noqa: E402

import bpy  # noqa: E402


def terrain(vertices):
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    side = max(2, round(vertices ** 0.5))
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=side - 1, y_subdivisions=side - 1, size=100.0)
    grid = bpy.context.active_object
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    bpy.context.scene.collection.objects.link(sun)
    sun.rotation_euler = (0.6, 0.2, 0.0)
    bpy.context.scene.world = bpy.data.worlds.new("Sky")
    bpy.context.scene.world.color = (0.3, 0.4, 0.6)
    return grid


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--vertices', type=int, default=2_000_000)
    args = parser.parse_args()
    package = load_lambert_bake(register=True)
    from lambert_bake.engine import BakeSettings, Job, bake_steps
    from lambert_bake.operators.modal import STEP_SECONDS
    grid = terrain(args.vertices)
    settings = BakeSettings(shadows=True, world=True)
    job = Job(bake_steps(bpy.context, settings, [grid]))
    durations, names = [], []
    start = time.perf_counter()
    while True:
        began = time.perf_counter()
        going = job.step()
        durations.append(time.perf_counter() - began)
        names.append(job.status[0])
        if not going or time.perf_counter() - start > 8.0:   # Esc, 8 s into the bake
            break
    began = time.perf_counter()
    job.cancel()
    cancel = time.perf_counter() - began
    unchanged = "LambertBake" not in grid.data.attributes
    slowest = max(range(len(durations)), key=durations.__getitem__)
    print(f"{len(grid.data.vertices):,} vertices, a sun and a world, shadows on ({package.__name__})")
    print(f"steps in the first 8 s: {len(durations)}; median {statistics.median(durations) * 1000:.0f} ms, "
          f"largest {durations[slowest] * 1000:.0f} ms ({names[slowest]})")
    later = max(durations[2:]) if len(durations) > 2 else 0.0   # once the mesh is read and its ray tree built
    print(f"the second step (reading the mesh, its start directions, Blender building the casters' ray tree at "
          f"the first cast): {durations[1] * 1000:.0f} ms; the largest after it: {later * 1000:.0f} ms")
    print(f"cancel(): {cancel * 1000:.0f} ms; worst wait from Esc: {STEP_SECONDS * 1000:.0f} ms of steps + "
          f"{durations[slowest] * 1000:.0f} ms + {cancel * 1000:.0f} ms = "
          f"{(STEP_SECONDS + durations[slowest] + cancel) * 1000:.0f} ms")
    print(f"file unchanged after the cancel: {unchanged}")


if __name__ == '__main__':
    main()
