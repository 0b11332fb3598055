# SPDX-License-Identifier: GPL-3.0-or-later
"""Digests of the colours a bake writes, to show a change to the code keeps them bit for bit.

    python scripts/colour_fingerprint.py OUT.json [--sponza]

Bakes the demo scene (and with ``--sponza`` the Crytek Sponza under three lights) with
every method, in both domains, shadows and a world on, through the command line's entry
point (the same on any code layout), plus one comparison; writes each attribute's SHA-256
per object.  Run it on two versions and compare the files with ``cmp``.
"""

import hashlib
import json
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from addon_loader import load_lambert_bake  # noqa: E402

import bpy  # noqa: E402
import numpy as np  # noqa: E402

SPECS = ['REFERENCE', 'SQRT_TABLE:21', 'SQRT_TABLE:2001:NEAREST', 'INTEGRATED:201', 'FAST_RSQRT']


def digests(objects):
    found = {}
    for obj in objects:
        for attribute in obj.data.color_attributes:
            values = np.empty(len(attribute.data) * 4, np.float32)
            attribute.data.foreach_get('color', values)
            found[f"{obj.name}/{attribute.name}"] = hashlib.sha256(values.tobytes()).hexdigest()
    return found


def bake_every_method(cli, scene_name, out):
    for spec in SPECS:
        method, *rest = spec.split(':')
        options = ['--method', method]
        if rest:
            options += ['--table-size', rest[0]]
        if len(rest) > 1:
            options += ['--rounding', rest[1]]
        for domain in ('POINT', 'CORNER'):
            name = f"LB_{spec.replace(':', '_')}_{domain}"
            code = cli.main(['bake', '--quiet', '--domain', domain, '--attribute', name, *options])
            assert code == 0, (scene_name, spec, domain, code)
    ao = cli.main(['bake', '--quiet', '--bake-type', 'AO', '--attribute', 'LB_AO', '--world-samples', '32'])
    assert ao == 0
    blended = cli.main(['bake', '--quiet', '--attribute', 'LB_REFERENCE_POINT', '--blend-mode', 'MULTIPLY',
                        '--channel', 'G', '--normalize', '--lights', 'Sun' if scene_name == 'demo' else 'Sky'])
    assert blended == 0
    with tempfile.TemporaryDirectory() as folder:
        assert cli.main(['compare', '--quiet', '--methods', ','.join(SPECS), '--out', folder]) == 0
    meshes = [obj for obj in bpy.context.scene.objects if obj.type == 'MESH']
    out[scene_name] = digests(meshes)


def demo(package, out):
    from demo_scene import build_demo_scene
    build_demo_scene()
    for obj in bpy.context.scene.objects:
        obj.select_set(obj.type == 'MESH')
    bake_every_method(package.cli, 'demo', out)


def sponza(package, out):
    from shared_data import SPONZA, data_directory, import_mesh_file
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    with tempfile.TemporaryDirectory() as scratch:
        objects = import_mesh_file(data_directory() / SPONZA, scratch)
    for kind, name, location, energy in (('POINT', "Atrium", (0.0, 0.0, 400.0), 2.0e7),
                                         ('SUN', "Sky", (0.0, 0.0, 2000.0), 3.0),
                                         ('SPOT', "Gallery", (-900.0, 300.0, 600.0), 5.0e7)):
        light = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
        light.data.energy = energy
        light.location = location
        light.rotation_euler = (0.3, 0.2, 0.0)
        bpy.context.scene.collection.objects.link(light)
    bpy.context.scene.world = bpy.data.worlds.new("Sky")
    bpy.context.scene.world.color = (0.3, 0.4, 0.6)
    for obj in objects:
        obj.select_set(True)
    bpy.context.view_layer.update()
    bake_every_method(package.cli, 'sponza', out)


def main(argv):
    package = load_lambert_bake(register=True)
    out = {}
    demo(package, out)
    if '--sponza' in argv:
        sponza(package, out)
    pathlib.Path(argv[0]).write_text(json.dumps(out, indent=1, sort_keys=True))
    print(f"{sum(len(v) for v in out.values())} attribute digests written to {argv[0]}")


if __name__ == '__main__':
    main(sys.argv[1:])
