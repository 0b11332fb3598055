# SPDX-License-Identifier: GPL-3.0-or-later
"""The README's shadow pictures: the Crytek Sponza's atrium (the paper's view, its point
light and a sun through the open roof) baked into face corners without shadows, with them,
and with them after its long edges were cut (shadows are sampled at the mesh's corners: the
model's floor is a few large faces), each rendered with Workbench (flat lighting, attribute
color).

Usage: python scripts/render_shadows.py [--out DIR]
Writes DIR/sponza_no_shadows.png, DIR/sponza_shadows.png and DIR/sponza_shadows_cut.png
(default DIR: out/shadows); Blender prints each bake's summary.
"""

import argparse
import pathlib
import sys
import tempfile

import bpy
import bmesh  # after bpy: the bpy module provides it
from mathutils import Vector

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO, load_lambert_bake  # noqa: E402
from reproduce_paper import build_scene  # noqa: E402
from shared_data import SPONZA, data_directory  # noqa: E402

SUN_DIRECTION = (0.35, 0.15, -1.0)   # the way its light travels
SUN_STRENGTH = 1.5
LONGEST_EDGE = 25.0   # centimetres, as the model is


def add_sun():
    sun = bpy.data.objects.new("Sky", bpy.data.lights.new("Sky", 'SUN'))
    sun.data.energy, sun.data.angle = SUN_STRENGTH, 0.0
    sun.rotation_euler = Vector(SUN_DIRECTION).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.scene.collection.objects.link(sun)


def cut_long_edges(objects, longest):
    """Halve every edge longer than ``longest`` until none is: what an artist does (Subdivide,
    or a remesh) so that a shadow falls between vertices close enough to show it."""
    for obj in objects:
        mesh = bmesh.new()
        mesh.from_mesh(obj.data)
        while True:
            long_edges = [edge for edge in mesh.edges if edge.calc_length() > longest]
            if not long_edges:
                break
            bmesh.ops.subdivide_edges(mesh, edges=long_edges, cuts=1, use_grid_fill=True)
        mesh.to_mesh(obj.data)
        mesh.free()


def bake_and_render(scene, path, **options):
    """Bake the selected meshes into face corners with ``options`` and render to ``path``."""
    from lambert_bake.engine.compare.renders import render_to
    if bpy.ops.lambert_bake.bake(domain='CORNER', **options) != {'FINISHED'}:
        sys.exit("the bake failed")
    render_to(scene, path)
    print(f"{path.name}: written", file=sys.stderr)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / 'shadows')
    args = parser.parse_args(argv)
    if not (data_directory() / SPONZA).exists():
        sys.exit(f"{data_directory() / SPONZA} is absent: the Crytek Sponza lives in ../shared/data")
    load_lambert_bake(register=True)
    from lambert_bake.engine.compare.renders import setup_attribute_render
    meshes = build_scene(tempfile.mkdtemp())
    add_sun()
    scene = bpy.context.scene
    scene.lambert_bake.threads = 0
    setup_attribute_render(scene)
    args.out.mkdir(parents=True, exist_ok=True)
    bake_and_render(scene, args.out / "sponza_no_shadows.png", shadows=False)
    bake_and_render(scene, args.out / "sponza_shadows.png", shadows=True)
    cut_long_edges(meshes, LONGEST_EDGE)
    bake_and_render(scene, args.out / "sponza_shadows_cut.png", shadows=True)


if __name__ == '__main__':
    main()
