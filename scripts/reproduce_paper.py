# SPDX-License-Identifier: GPL-3.0-or-later
"""Reproduce the paper's evaluation on its scene, the Crytek Sponza.

A fixed camera looks down the atrium, one point light hangs inside it, and the comparison
runs the paper's methods (REFERENCE; SQRT_TABLE and INTEGRATED with 21, 201 and 2001
entries) on the whole model, per vertex.

Usage: python scripts/reproduce_paper.py [--out DIR] [--docs DIR]
Writes DIR/compare-<date>-<time>/ (default DIR: out/paper) and prints the paper's figures
beside ours; with --docs, copies the masks, contact sheet and chart there for the README.
"""

import argparse
import json
import pathlib
import shutil
import sys
import tempfile

import bpy
from mathutils import Vector

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO, load_lambert_bake  # noqa: E402
from shared_data import SPONZA, data_directory, import_mesh_file  # noqa: E402

# The model is in centimetres, its atrium along X.
CAMERA_LOCATION = (980.0, -30.0, 170.0)
CAMERA_TARGET = (-1200.0, 0.0, 420.0)
CAMERA_LENS_MM = 18.0
LIGHT_LOCATION = (0.0, 0.0, 450.0)
LIGHT_POWER_W = 6.0e6
AMBIENT = (0.02, 0.02, 0.02)

PAPER_EQ6_PERCENT = {21: 0.71, 2001: 0.0066}
PAPER_SPEED = {'SQRT_TABLE': "slightly slower than REFERENCE", 'INTEGRATED': "up to 2x REFERENCE"}


def build_scene(scratch):
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    scene = bpy.context.scene
    meshes = import_mesh_file(data_directory() / SPONZA, scratch)
    light = bpy.data.objects.new("Atrium Light", bpy.data.lights.new("Atrium Light", 'POINT'))
    light.data.energy = LIGHT_POWER_W
    light.data.shadow_soft_size = 0.0
    light.location = LIGHT_LOCATION
    scene.collection.objects.link(light)
    camera = bpy.data.objects.new("Atrium Camera", bpy.data.cameras.new("Atrium Camera"))
    camera.data.lens = CAMERA_LENS_MM
    camera.data.clip_start, camera.data.clip_end = 10.0, 10000.0
    camera.location = CAMERA_LOCATION
    camera.rotation_euler = (Vector(CAMERA_TARGET) - Vector(CAMERA_LOCATION)).to_track_quat('-Z', 'Y').to_euler()
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.world = None
    settings = scene.lambert_bake
    settings.domain = 'POINT'
    settings.ambient = AMBIENT
    settings.threads = 1  # the paper's timings are on one core
    settings.shadows = False  # the paper shades with Lambert's cosine alone
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in meshes)
    bpy.context.view_layer.objects.active = meshes[0]
    return meshes


def paper_table(report):
    """Markdown: the paper's figures beside ours."""
    by_label = {entry['label']: entry for entry in report['methods']}
    lines = ["| method | paper eq. 6 | our eq. 6 | our differing pixels | our speed vs REFERENCE | paper speed |",
             "|---|---|---|---|---|---|"]
    for method in ('SQRT_TABLE', 'INTEGRATED'):
        for size in (21, 201, 2001):
            entry = by_label[f"{method} {size}"]
            paper = f"{PAPER_EQ6_PERCENT[size]} %" if size in PAPER_EQ6_PERCENT else "(figure 2 only)"
            lines.append(f"| {method} {size} | {paper} | {entry['image_eq6_percent']:.4f} % "
                         f"| {entry['differing_pixel_fraction']:.2%} | {entry['speed_vs_reference']:.2f}x "
                         f"| {PAPER_SPEED[method]} |")
    return "\n".join(lines)


def sponza_arguments(argv, description, out_name, docs_help):
    """``--out`` (default out/``out_name``) and ``--docs``, checked: the Sponza must be there;
    then the add-on is loaded."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / out_name)
    parser.add_argument('--docs', type=pathlib.Path, help=docs_help)
    args = parser.parse_args(argv)
    if not (data_directory() / SPONZA).exists():
        sys.exit(f"{data_directory() / SPONZA} is absent: the Crytek Sponza lives in ../shared/data")
    load_lambert_bake(register=True)
    return args


def main(argv=None):
    args = sponza_arguments(argv, __doc__.splitlines()[0], 'paper', "copy the figures here (the README's docs/paper)")
    build_scene(tempfile.mkdtemp())
    if bpy.ops.lambert_bake.compare(directory=str(args.out)) != {'FINISHED'}:
        sys.exit("the comparison failed")
    report_path = pathlib.Path(bpy.context.scene.lambert_bake.last_compare_report)
    report = json.loads(report_path.read_text())
    print(f"\nComparison written to {report_path.parent}\n")
    print(paper_table(report))
    if args.docs:
        args.docs.mkdir(parents=True, exist_ok=True)
        names = ['contact_sheet.png', 'chart.png', 'REFERENCE.png'] + [entry['mask_file'] for entry in report['methods']
                                                                        if entry['method'] != 'REFERENCE']
        for name in names:
            shutil.copyfile(report_path.parent / name, args.docs / name)
        (args.docs / 'paper_table.md').write_text(paper_table(report) + "\n")
        (args.docs / 'report.md').write_text((report_path.parent / 'report.md').read_text())
        print(f"\nFigures copied to {args.docs}")


if __name__ == '__main__':
    main()
