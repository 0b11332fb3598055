# SPDX-License-Identifier: GPL-3.0-or-later
"""The main job: build the demo scene, bake it and compare the paper's methods on it with the
command line, then render the result and the methods side by side with Workbench.

Usage: python scripts/demo.py [--out DIR]   (scripts/demo.sh sets up the environment first)
Writes DIR/demo.blend (the scene, baked, with every compared method's attribute and the
side-by-side layout), DIR/compare/compare-<date>-<time>/ (the comparison: renders, masks,
contact sheet, chart, report.md and report.json), DIR/demo.png (the render) and
DIR/side_by_side.png (the methods laid out beside the monkey).
"""

import argparse
import os
import pathlib
import subprocess
import sys

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO, load_lambert_bake  # noqa: E402
from demo_scene import build_demo_scene  # noqa: E402

RUNNER = REPO / 'scripts' / 'lambert_bake.py'


def lambert_bake(*arguments):
    """The command line, as a pipeline runs it (``blender -b -c lambert_bake ...``)."""
    # As from a shell: os.environ lacks the $OCIO that bpy set in this process's C environment.
    subprocess.run([sys.executable, str(RUNNER), *map(str, arguments)], check=True, env=dict(os.environ))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / 'demo')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    blend = args.out / 'demo.blend'
    load_lambert_bake(register=True)
    from lambert_bake.engine import BakeError
    from lambert_bake.engine.compare.images import openimageio
    from lambert_bake.engine.compare import side_by_side
    from lambert_bake.engine.compare.renders import framed_camera, render_to, setup_attribute_render
    build_demo_scene()
    bpy.context.scene.lambert_bake.domain = 'CORNER'
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))

    lambert_bake('bake', blend, '--domain', 'CORNER', '--ambient', '0.03,0.03,0.035', '--save')
    try:
        openimageio()
        lambert_bake('compare', blend, '--out', args.out / 'compare', '--save')
        compared = True
    except BakeError as error:
        print(f"Comparison skipped: {error}")
        compared = False

    bpy.ops.wm.open_mainfile(filepath=str(blend))
    scene = bpy.context.scene
    setup_attribute_render(scene)
    render_to(scene, args.out / 'demo.png')
    if compared:
        monkey = bpy.data.objects["Suzanne"]
        bpy.context.view_layer.objects.active = monkey
        for space in side_by_side.viewports(bpy.context):   # the row is laid out for the camera's view
            space.region_3d.view_perspective = 'CAMERA'
        bpy.ops.lambert_bake.side_by_side()
        row = [monkey] + list(scene.lambert_bake.side_by_side.objects)
        with framed_camera(scene, row, direction=tuple(scene.camera.matrix_world.col[2][:3])):
            render_to(scene, args.out / 'side_by_side.png')
        print(f"Comparison: {pathlib.Path(scene.lambert_bake.last_compare_report).parent} (see report.md)")
    bpy.ops.wm.save_mainfile()
    print(f"Demo written: {args.out / 'demo.png'}, {args.out / 'side_by_side.png'}, {blend}")


if __name__ == '__main__':
    main()
