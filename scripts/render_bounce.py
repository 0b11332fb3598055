# SPDX-License-Identifier: GPL-3.0-or-later
"""The README's bounced-light pictures: the Crytek Sponza's atrium (the paper's view) under
a sun light and the procedural sky image (without its sun), baked into face corners at the
default World Samples after its edges longer than 1 m were cut: direct light only, then with
2 bounces, then Cycles' Diffuse bake (Direct and Indirect, 2 bounces, ``CYCLES_SAMPLES``
samples every one taken) of the same meshes joined into one object; each rendered with
Workbench (flat lighting, attribute color).

Usage: python scripts/render_bounce.py [--out DIR]
Writes DIR/sponza_direct.png, DIR/sponza_bounced.png and DIR/sponza_cycles.png (default DIR:
out/bounce), and prints each bake's time.
"""

import argparse
import pathlib
import sys
import time

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO  # noqa: E402
from render_shadows import add_sun, bake_and_render  # noqa: E402
from render_world import atrium_under_the_sky  # noqa: E402

BOUNCES = 2
CYCLES_SAMPLES = 64


def cycles_render(scene, meshes, path):
    """Cycles' bake of the meshes joined into one, rendered to ``path`` as ours are."""
    from lambert_bake.engine.compare.renders import render_to, setup_attribute_render
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in meshes)
    bpy.context.view_layer.objects.active = meshes[0]
    bpy.ops.object.join()
    joined = bpy.context.active_object
    colors = joined.data.color_attributes
    colors.active_color = colors.new("Cycles", 'FLOAT_COLOR', 'CORNER')
    colors.render_color_index = colors.active_color_index
    scene.render.engine = 'CYCLES'
    cycles = scene.cycles
    cycles.samples, cycles.use_adaptive_sampling, cycles.device = CYCLES_SAMPLES, False, 'CPU'
    cycles.max_bounces = cycles.diffuse_bounces = BOUNCES
    start = time.perf_counter()
    bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT', 'INDIRECT'}, target='VERTEX_COLORS')
    print(f"Cycles' bake: {time.perf_counter() - start:.1f} s", file=sys.stderr)
    setup_attribute_render(scene)
    render_to(scene, path)
    print(f"{path.name}: written", file=sys.stderr)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / 'bounce')
    args = parser.parse_args(argv)
    scene, meshes = atrium_under_the_sky(args.out)
    add_sun()
    for name, bounces in (("sponza_direct.png", 0), ("sponza_bounced.png", BOUNCES)):
        start = time.perf_counter()
        bake_and_render(scene, args.out / name, shadows=True, world=True, bounces=bounces)
        print(f"{bounces} bounces: {time.perf_counter() - start:.1f} s with the render", file=sys.stderr)
    cycles_render(scene, meshes, args.out / "sponza_cycles.png")


if __name__ == '__main__':
    main()
