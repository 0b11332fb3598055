# SPDX-License-Identifier: GPL-3.0-or-later
"""The main job: build the demo scene, bake it with Lambert Bake, render it with Workbench.

Usage: python scripts/demo.py [--out DIR]   (scripts/demo.sh sets up the environment first)
Writes DIR/demo.png (the render) and DIR/demo.blend (the baked scene).
"""

import argparse
import pathlib
import sys

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO, load_lambert_bake  # noqa: E402
from demo_scene import build_demo_scene, setup_attribute_render  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / 'demo')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    load_lambert_bake(register=True)
    meshes = build_demo_scene()
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in meshes)
    bpy.context.view_layer.objects.active = meshes[0]
    bpy.ops.lambert_bake.bake(method='REFERENCE', domain='CORNER', ambient=(0.03, 0.03, 0.035))
    scene = bpy.context.scene
    setup_attribute_render(scene)
    scene.render.filepath = str(args.out / 'demo.png')
    bpy.ops.render.render(write_still=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(args.out / 'demo.blend'))
    print(f"Demo written: {args.out / 'demo.png'} and {args.out / 'demo.blend'}")


if __name__ == '__main__':
    main()
