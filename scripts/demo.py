# SPDX-License-Identifier: GPL-3.0-or-later
"""The main job: build the demo scene, bake it with Lambert Bake, render it with Workbench,
and compare the paper's methods on it.

Usage: python scripts/demo.py [--out DIR]   (scripts/demo.sh sets up the environment first)
Writes DIR/demo.png (the render), DIR/compare/compare-<date>-<time>/ (the comparison: renders,
masks, contact sheet, chart, report.md and report.json), DIR/side_by_side.png (the methods laid
out beside the monkey) and DIR/demo.blend (the baked scene, with every compared method's
attribute and the side-by-side layout).
"""

import argparse
import pathlib
import sys

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO, load_lambert_bake  # noqa: E402
from demo_scene import build_demo_scene  # noqa: E402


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
    from lambert_bake.operators.renders import render_to, setup_attribute_render
    setup_attribute_render(scene)
    render_to(scene, args.out / 'demo.png')
    comparison = compare_methods(scene, args.out / 'compare')
    bpy.ops.wm.save_as_mainfile(filepath=str(args.out / 'demo.blend'))
    print(f"Demo written: {args.out / 'demo.png'}, {args.out / 'demo.blend'}; {comparison}")


def compare_methods(scene, directory):
    """The paper's comparison on the demo, where this Blender has OpenImageIO."""
    from lambert_bake.operators.errors import BakeError
    from lambert_bake.operators.image_files import openimageio
    try:
        openimageio()
    except BakeError as error:
        return f"comparison skipped: {error}"
    scene.lambert_bake.domain = 'CORNER'
    bpy.ops.lambert_bake.compare(directory=str(directory))
    report = pathlib.Path(scene.lambert_bake.last_compare_report)
    render_side_by_side(scene, bpy.data.objects["Suzanne"], directory.parent / 'side_by_side.png')
    return f"comparison in {report.parent} (see report.md), side by side in {directory.parent / 'side_by_side.png'}"


def render_side_by_side(scene, obj, path):
    """The methods laid out beside the monkey, rendered from a camera framed on the row."""
    from lambert_bake.operators.renders import framed_camera, render_to
    bpy.context.view_layer.objects.active = obj
    bpy.ops.lambert_bake.side_by_side()
    row = [obj] + list(scene.lambert_bake.side_by_side.objects)
    with framed_camera(scene, row, direction=(0.0, -1.0, 0.35), wide=True):
        render_to(scene, path)


if __name__ == '__main__':
    main()
