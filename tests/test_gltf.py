# SPDX-License-Identifier: GPL-3.0-or-later
"""Into a game engine: a bake exported with Blender's bundled glTF exporter arrives in the
.glb's COLOR_0, read back by a reader of its own (not Blender's importer)."""

import json
import os
import struct
import subprocess
import sys

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, read_colors, select_only

COMPONENTS = {5126: (np.float32, 1.0), 5123: (np.uint16, 65535.0), 5121: (np.uint8, 255.0)}
WIDTHS = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4}


def read_glb(path):
    """The first mesh's primitives as (positions, normals, colors), each (n, 3), straight from
    the file's JSON and binary chunks (glTF 2.0, section 4.4)."""
    data = path.read_bytes()
    magic, version, _ = struct.unpack_from('<4sII', data)
    assert magic == b'glTF' and version == 2
    length, kind = struct.unpack_from('<I4s', data, 12)
    assert kind == b'JSON'
    document = json.loads(data[20:20 + length])
    binary_at = 20 + length
    binary_length, binary_kind = struct.unpack_from('<I4s', data, binary_at)
    assert binary_kind == b'BIN\x00'
    binary = data[binary_at + 8:binary_at + 8 + binary_length]

    def accessor(index):
        entry = document['accessors'][index]
        view = document['bufferViews'][entry['bufferView']]
        dtype, scale = COMPONENTS[entry['componentType']]
        width = WIDTHS[entry['type']]
        start = view.get('byteOffset', 0) + entry.get('byteOffset', 0)
        stride = view.get('byteStride', width * np.dtype(dtype).itemsize)
        rows = np.ndarray((entry['count'], width), dtype, binary, start, (stride, np.dtype(dtype).itemsize))
        values = rows.astype(np.float64)
        return values / scale if entry.get('normalized') or dtype is not np.float32 else values
    found = {'POSITION': [], 'NORMAL': [], 'COLOR_0': []}
    for primitive in document['meshes'][0]['primitives']:
        for name, rows in found.items():
            rows.append(accessor(primitive['attributes'][name])[:, :3])
    return tuple(np.concatenate(rows) for rows in found.values())


def baked_by_position(obj, name, domain):
    """Blender's elements by position, in glTF's Y-up axes: position -> [(normal, baked linear RGB)]."""
    mesh = obj.data
    vertices = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get('co', vertices)
    vertices = vertices.reshape(-1, 3)
    normals = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertex_normals.foreach_get('vector', normals)
    if domain == 'CORNER':
        corner_vertices = np.empty(len(mesh.loops), np.int32)
        mesh.loops.foreach_get('vertex_index', corner_vertices)
        vertices = vertices[corner_vertices]
        normals = np.empty(len(mesh.loops) * 3, np.float32)
        mesh.corner_normals.foreach_get('vector', normals)
    groups = {}
    for position, normal, color in zip(vertices, normals.reshape(-1, 3), read_colors(mesh, name)[:, :3]):
        x, y, z = (float(value) for value in position)
        groups.setdefault((x, z, -y), []).append((np.array([normal[0], normal[2], -normal[1]]), color))
    return groups


def corner_of(elements, normal):
    """The element at a position whose normal is the exported vertex's: a corner of its face."""
    return max(elements, key=lambda element: float(element[0] @ normal))[1]


# The export runs in a Blender of its own, which leaves at once: the PyPI bpy 4.2 module
# crashes at exit after any glTF export, whatever else it did.
EXPORT = """
import os, sys
import bpy, addon_utils
bpy.ops.wm.open_mainfile(filepath=sys.argv[1])
addon_utils.enable("io_scene_gltf2")
done = bpy.ops.export_scene.gltf(filepath=sys.argv[2], export_format='GLB', use_selection=True,
                                 export_vertex_color='ACTIVE', export_materials='NONE')
print("EXPORTED", sorted(done), flush=True)
os._exit(0)
"""


def export_glb(tmp_path):
    blend, glb = tmp_path / "sphere.blend", tmp_path / "sphere.glb"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    done = subprocess.run([sys.executable, "-c", EXPORT, str(blend), str(glb)], capture_output=True, text=True,
                          timeout=300, env=dict(os.environ))
    assert "EXPORTED ['FINISHED']" in done.stdout, done.stdout[-2000:] + done.stderr[-2000:]
    return glb


@pytest.mark.parametrize('domain', ['POINT', 'CORNER'])
@pytest.mark.parametrize('color_type', ['FLOAT_COLOR', 'BYTE_COLOR'])
def test_the_bake_arrives_in_a_glb_as_color_0(scene, tmp_path, domain, color_type):
    sphere = add_sphere(segments=24, rings=12)
    if domain == 'CORNER':   # flat: each face's corners of a vertex take their own light
        sphere.data.shade_flat()
    add_light('POINT', location=(2.0, -2.0, 3.0), energy=800.0)
    add_light('SUN', target=(0.3, 0.2, -1.0), energy=1.5)
    select_only(sphere)
    assert bpy.ops.lambert_bake.bake(domain=domain, color_type=color_type, normalize=True,
                                     attribute_name="Light") == {'FINISHED'}
    positions, normals, colors = read_glb(export_glb(tmp_path))
    groups = baked_by_position(sphere, "Light", domain)
    assert len(positions) >= (len(sphere.data.loops) if domain == 'CORNER' else len(sphere.data.vertices)) * 0.9
    errors = [np.abs(color - corner_of(groups[tuple(float(v) for v in position)], normal)).max()
              for position, normal, color in zip(positions.astype(np.float32), normals, colors)]
    # Byte colours are 8-bit sRGB in Blender and linear in glTF: one step of 255 in sRGB.
    assert max(errors) < (1.0 / 255.0 if color_type == 'BYTE_COLOR' else 1e-4)
    assert colors.max() == pytest.approx(1.0, abs=0.01)   # Normalize: the brightest is 1
