# SPDX-License-Identifier: GPL-3.0-or-later
"""The README's main job: the demo scene is baked, rendered, compared and saved."""

import json
import subprocess
import sys

import bpy
import numpy as np

from conftest import REPO


def test_main_job_writes_a_baked_render_and_file(addon, tmp_path):
    done = subprocess.run([sys.executable, str(REPO / 'scripts' / 'demo.py'), '--out', str(tmp_path)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    image = bpy.data.images.load(str(tmp_path / 'demo.png'))
    try:
        assert tuple(image.size) == (960, 540)
        pixels = np.empty(960 * 540 * 4, np.float32)
        image.pixels.foreach_get(pixels)
        rgb = pixels.reshape(540, 960, 4)[..., :3]
        # The lights are coloured: a lit render has many distinct colours, not a flat grey.
        assert len(np.unique((rgb * 255).round().reshape(-1, 3), axis=0)) > 2000
    finally:
        bpy.data.images.remove(image)

    if hasattr(bpy.utils, 'expose_bundled_modules'):
        (folder,) = (tmp_path / 'compare').iterdir()
        report = json.loads((folder / 'report.json').read_text())
        assert len(report['methods']) == 7 and (folder / 'contact_sheet.png').exists()
        assert str(folder) in done.stdout
        attributes = {entry['attribute'] for entry in report['methods']}
    else:
        assert "Comparison skipped: Comparing needs OpenImageIO" in done.stdout
        attributes = set()

    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / 'demo.blend'))
    layout = bpy.context.scene.lambert_bake.side_by_side
    laid_out = set(layout.objects) if layout else set()
    meshes = [obj for obj in bpy.data.objects if obj.type == 'MESH' and obj not in laid_out]
    assert len(meshes) == 5
    if attributes:
        assert len(laid_out) == 2 * len(attributes)   # a copy and a label per method
        assert (tmp_path / 'side_by_side.png').stat().st_size > 10_000
    for obj in meshes:
        attribute = obj.data.color_attributes["LambertBake"]
        assert attribute.domain == 'CORNER' and obj.data.color_attributes.active_color_name == "LambertBake"
        assert attributes <= set(obj.data.color_attributes.keys())
    assert {obj.data.type for obj in bpy.data.objects if obj.type == 'LIGHT'} == {'SUN', 'POINT', 'SPOT', 'AREA'}
