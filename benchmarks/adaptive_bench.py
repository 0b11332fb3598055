# SPDX-License-Identifier: GPL-3.0-or-later
"""Adaptive sampling against the same rays spent evenly: the Crytek Sponza's 393 objects
(145,205 vertices) under a uniform sky, under the sky image with a sun 1000 times its sky
(the world benchmark's), and its ambient occlusion within 3 m.

    python benchmarks/adaptive_bench.py [--samples 16,32,64,128] [--reference 1024]

Each count is baked with Adaptive Sampling off and on (a re-bake, timed; the rays cast
counted), and judged against a uniform bake of ``--reference`` rays drawn with another seed
(every element's sample points shifted by a constant), so the error is the noise alone, not
shared with the bake judged.  Against Cycles, the bias beyond the noise is the world
benchmark's (docs/performance.md).  Errors: the mean absolute error over the mean, over the
elements above 1 % of the reference's maximum, as the world benchmark judges.
"""

import argparse
import json
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / 'scripts'), str(HERE)]
from addon_loader import load_lambert_bake  # noqa: E402

import numpy as np  # noqa: E402

OTHER_SEED = np.float32(0.381966)   # the reference's shift of every element's points


class Captured:
    """The per-element light (red) of the bakes' sky and AO passes, in the order they are
    cast, and the rays cast."""

    def __init__(self, world_kernels, raycast):
        self.means, self.rays = [], 0
        for name in ('_visible_means', '_image_means'):
            setattr(world_kernels, name, self._captured(getattr(world_kernels, name)))
        cast = raycast.RayEngine.cast

        def counted(engine, origins, *arguments):
            self.rays += len(origins)
            return cast(engine, origins, *arguments)
        raycast.RayEngine.cast = counted

    def _captured(self, means_of):
        def captured(*arguments):
            means = yield from means_of(*arguments)
            self.means.append(means[0].copy())
            return means
        return captured

    def take(self):
        means, rays = np.concatenate(self.means), self.rays
        self.means, self.rays = [], 0
        return means, rays


def another_seed(light_shapes):
    """Shift every element's sample points by ``OTHER_SEED`` (restored by the call returned)."""
    shifts = light_shapes.element_shifts

    def shifted(positions, seed=0):
        moved = shifts(positions, seed) + OTHER_SEED
        return moved - (moved >= 1.0)
    light_shapes.element_shifts = shifted
    return lambda: setattr(light_shapes, 'element_shifts', shifts)


def error(values, reference):
    judged = reference > 0.01 * reference.max()
    return float(np.abs(values - reference)[judged].sum() / reference[judged].sum())


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--samples', default="16,32,64,128")
    parser.add_argument('--reference', type=int, default=1024)
    parser.add_argument('--json', type=pathlib.Path)
    parser.add_argument('--cases', default="uniform sky,sky image with a sun,AO within 3 m")
    args = parser.parse_args()
    load_lambert_bake(register=True)
    import bpy
    from lambert_bake.engine import BakeSettings, bake
    from lambert_bake.engine.rays import raycast
    from lambert_bake.kernels import light_shapes, world
    from procedural_sky import image_world, uniform_world
    from scene_bench import select
    from world_bench import AO_DISTANCE, SKY_COLOUR, sponza

    objects = sponza()
    select(objects)
    captured = Captured(world, raycast)
    rows = {}
    for case, bake_type, make_world in (
            ('uniform sky', 'LIGHTING', lambda scene: uniform_world(scene, SKY_COLOUR)),
            ('sky image with a sun', 'LIGHTING', lambda scene: image_world(scene, (0.0, 0.0, 0.5), 1.0, sun=1000.0)),
            ('AO within 3 m', 'AO', lambda scene: uniform_world(scene, SKY_COLOUR))):
        if case not in args.cases.split(','):
            continue
        make_world(bpy.context.scene)
        def settings(samples, adaptive):
            return BakeSettings(bake_type=bake_type, world_samples=samples, adaptive_sampling=adaptive,
                                ao_distance=AO_DISTANCE)
        restore = another_seed(light_shapes)
        bake(bpy.context, settings(args.reference, False))
        restore()
        reference, _ = captured.take()
        rows[case] = []
        for samples in (int(count) for count in args.samples.split(',')):
            for adaptive in (False, True):
                bake(bpy.context, settings(samples, adaptive))   # the first bake builds what a re-bake keeps
                captured.take()
                began = time.perf_counter()
                bake(bpy.context, settings(samples, adaptive))
                seconds = time.perf_counter() - began
                values, rays = captured.take()
                row = {'samples': samples, 'adaptive': adaptive, 'seconds': seconds, 'rays': rays,
                       'error': error(values, reference)}
                rows[case].append(row)
                print(f"{case}, {samples} rays, adaptive {'on ' if adaptive else 'off'}: {seconds:5.2f} s, "
                      f"{rays / len(values):6.1f} rays an element, error {row['error']:.2%}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == '__main__':
    main()
