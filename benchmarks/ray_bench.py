# SPDX-License-Identifier: GPL-3.0-or-later
"""What a ray of a world bake costs, and where the time goes: the Crytek Sponza's 393
objects under a uniform sky, then the same rays cast again, bare, on the same casters.

    python benchmarks/ray_bench.py [--samples N] [--domain POINT|CORNER] [--bake-type LIGHTING|AO]

The bake's casts are recorded (origins, directions, lengths) and timed in parts: writing the
rays into the ray mesh, Blender's evaluation (the Raycast node), reading the hits back; the
rest of the bake is numpy (directions, origins, weighing) and Blender's reading of the
scene.  Then the recorded rays are cast again through the same ray engine in batches of
``RAY_BATCH`` (writes and read-back included, as the bare node was measured): the bake's
rays per second against that bare rate is issue 24's per-ray line (within 1.3x).
"""

import argparse
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / 'scripts'), str(HERE)]
from addon_loader import load_lambert_bake  # noqa: E402

import numpy as np  # noqa: E402


class Recorder:
    """Times the ray engine's parts and keeps the rays cast; keeps the engines open."""

    def __init__(self, raycast):
        self.seconds = {'cast': 0.0, 'write': 0.0, 'evaluate': 0.0, 'tree': 0.0}
        self.rays, self.engines = [], []
        self._casting = False
        self._keep_rays = True
        engine = raycast.RayEngine
        engine.cast = self._timed_cast(engine.cast)
        engine._write = self._timed(engine._write, lambda: 'write')
        # Outside a cast, an evaluation builds the ray tree (its own step in a bake).
        engine._evaluate = self._timed(engine._evaluate, lambda: 'evaluate' if self._casting else 'tree')
        self._close = engine.close
        engine.close = lambda made: self.engines.append(made) if made not in self.engines else None

    def _timed(self, method, part):
        def timed(engine, *arguments):
            began = time.perf_counter()
            try:
                return method(engine, *arguments)
            finally:
                self.seconds[part()] += time.perf_counter() - began
        return timed

    def _timed_cast(self, cast):
        def timed(engine, *arguments):
            if self._keep_rays:
                self.rays.append(tuple(np.array(array, copy=True) for array in arguments))
            self._casting = True
            try:
                return self._timed(cast, lambda: 'cast')(engine, *arguments)
            finally:
                self._casting = False
        return timed

    def bare(self):
        """Seconds to cast the recorded rays again, on the engine that cast most of them."""
        self._keep_rays = False
        engine = max(self.engines, key=lambda made: made.casting)
        origins, directions, lengths = (np.concatenate(parts) for parts in zip(*self.rays))
        began = time.perf_counter()
        hits = engine.cast(origins, directions, lengths)
        return time.perf_counter() - began, len(origins), float(hits.mean())

    def close(self):
        for engine in self.engines:
            self._close(engine)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--samples', type=int, default=None)
    parser.add_argument('--domain', default='POINT')
    parser.add_argument('--bake-type', default='LIGHTING')
    args = parser.parse_args()
    load_lambert_bake(register=True)
    from lambert_bake.engine import BakeSettings, bake
    from lambert_bake.engine.rays import raycast
    from procedural_sky import uniform_world
    from scene_bench import select
    from world_bench import AO_DISTANCE, SKY_COLOUR, sponza

    objects = sponza()
    import bpy
    uniform_world(bpy.context.scene, SKY_COLOUR)
    select(objects)
    samples = args.samples or BakeSettings.world_samples
    settings = BakeSettings(bake_type=args.bake_type, world_samples=samples, domain=args.domain,
                            ao_distance=AO_DISTANCE)
    bake(bpy.context, settings)   # Blender's normals and the geometry cache, as a re-bake has them
    recorder = Recorder(raycast)
    began = time.perf_counter()
    result = bake(bpy.context, settings)
    total = time.perf_counter() - began
    rays = sum(len(origins) for origins, _, _ in recorder.rays)
    parts = recorder.seconds
    read_back = parts['cast'] - parts['write'] - parts['evaluate']
    print(f"Crytek Sponza, {len(objects)} objects, {result.elements:,} elements ({args.domain}), "
          f"{args.bake_type.lower()}, {samples} rays each")
    print(f"bake (a re-bake: normals and geometry kept): {total:.2f} s, {rays:,} rays: "
          f"{rays / total / 1e6:.2f} M rays/s")
    print(f"  casting: {parts['cast']:.2f} s (writing the rays {parts['write']:.2f}, Blender's evaluation "
          f"{parts['evaluate']:.2f}, reading hits {read_back:.2f}); the ray tree {parts['tree']:.2f} s; "
          f"the rest {total - parts['cast'] - parts['tree']:.2f} s")
    seconds, count, hit_share = recorder.bare()
    print(f"the same {count:,} rays cast bare in batches of {raycast.RAY_BATCH:,}: {seconds:.2f} s, "
          f"{count / seconds / 1e6:.2f} M rays/s ({hit_share:.1%} hit)")
    print(f"the bake's cost per ray over the bare cast's: {total / seconds:.2f}x (target 1.3x)")
    recorder.close()


if __name__ == '__main__':
    main()
