# SPDX-License-Identifier: GPL-3.0-or-later
"""How soon Esc stops a long bake: a 2M-vertex terrain lit by a sun and a world, with shadows.

    python benchmarks/cancel_bench.py [--vertices N]

A modal bake looks at its events between runs of ``STEP_SECONDS`` of steps, so Esc waits at
most for that run and the step under way, then ``cancel()``.  Prints the largest steps
and what they did (the largest is the wait: reading the mesh, finding where its rays start,
or Blender building one of the casters' ray trees), the largest step casting rays, the
cancel's time, that worst case, and that the file is unchanged.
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
    job = Job(bake_steps(bpy.context, settings, [grid], short_steps=True))   # as the modal bake's
    durations, names = [], []   # each step's time, and what it did (the status yielded before it)
    start = time.perf_counter()
    while True:
        names.append(job.status[0])
        began = time.perf_counter()
        going = job.step()
        durations.append(time.perf_counter() - began)
        if not going or time.perf_counter() - start > 8.0:   # Esc, 8 s into the bake
            break
    began = time.perf_counter()
    job.cancel()
    cancel = time.perf_counter() - began
    unchanged = "LambertBake" not in grid.data.attributes
    print(f"{len(grid.data.vertices):,} vertices, a sun and a world, shadows on ({package.__name__})")
    print(f"steps in the first 8 s: {len(durations)}; median {statistics.median(durations) * 1000:.0f} ms")
    for number in sorted(range(len(durations)), key=durations.__getitem__, reverse=True)[:3]:
        print(f"  step {number}: {durations[number] * 1000:.0f} ms, {names[number]}")
    rays = [duration for duration, name in zip(durations, names) if name.startswith(("Shadows", "World"))]
    print(f"the largest step casting rays: {max(rays) * 1000:.0f} ms")
    worst = max(durations)
    print(f"cancel(): {cancel * 1000:.0f} ms; worst wait from Esc: {STEP_SECONDS * 1000:.0f} ms of steps + "
          f"{worst * 1000:.0f} ms + {cancel * 1000:.0f} ms = {(STEP_SECONDS + worst + cancel) * 1000:.0f} ms")
    print(f"file unchanged after the cancel: {unchanged}")


if __name__ == '__main__':
    main()
