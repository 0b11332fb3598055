# SPDX-License-Identifier: GPL-3.0-or-later
"""The README's world pictures: the Crytek Sponza's atrium (the paper's view) lit by a sky
alone (the procedural sky image of ``procedural_sky``, without its sun), then by the same
sky and a sun light through the open roof, baked into face corners at the default World
Samples after its edges longer than 1 m were cut (the bake is sampled at the mesh's
corners: the model's floor is a few large faces), each rendered with Workbench (flat lighting, attribute color).

Usage: python scripts/render_world.py [--out DIR]
Writes DIR/sponza_sky.png and DIR/sponza_sky_sun.png (default DIR: out/world); Blender
prints each bake's summary.
"""

import argparse
import pathlib
import sys
import tempfile

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import REPO, load_lambert_bake  # noqa: E402
from procedural_sky import image_world  # noqa: E402
from render_shadows import add_sun, bake_and_render, cut_long_edges  # noqa: E402
from reproduce_paper import build_scene  # noqa: E402
from shared_data import SPONZA, data_directory  # noqa: E402

SKY_ROTATION = (0.0, 0.0, 0.5)
SKY_STRENGTH = 1.0
LONGEST_EDGE = 100.0   # centimetres: the sky's light varies slowly; finer costs rays


def atrium_under_the_sky(out):
    """The paper's view of the Sponza under the sky image without its sun, its long edges
    cut, set to render attributes, ``out`` made: (scene, meshes)."""
    if not (data_directory() / SPONZA).exists():
        sys.exit(f"{data_directory() / SPONZA} is absent: the Crytek Sponza lives in ../shared/data")
    load_lambert_bake(register=True)
    from lambert_bake.engine.compare.renders import setup_attribute_render
    meshes = build_scene(tempfile.mkdtemp())
    scene = bpy.context.scene
    bpy.data.objects["Atrium Light"].hide_render = True   # the sky alone, then with the sun
    image_world(scene, SKY_ROTATION, SKY_STRENGTH, sun=0.0)
    scene.lambert_bake.threads = 0
    scene.lambert_bake.ambient = (0.0, 0.0, 0.0)   # the sky is the ambient light now
    setup_attribute_render(scene)
    cut_long_edges(meshes, LONGEST_EDGE)
    out.mkdir(parents=True, exist_ok=True)
    return scene, meshes


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=pathlib.Path, default=REPO / 'out' / 'world')
    args = parser.parse_args(argv)
    scene, _ = atrium_under_the_sky(args.out)
    bake_and_render(scene, args.out / "sponza_sky.png", shadows=True, world=True)
    add_sun()
    bake_and_render(scene, args.out / "sponza_sky_sun.png", shadows=True, world=True)


if __name__ == '__main__':
    main()
