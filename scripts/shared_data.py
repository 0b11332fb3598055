# SPDX-License-Identifier: GPL-3.0-or-later
"""The third-party test meshes, read in place (never copied here): from the folder that
``LAMBERT_BAKE_DATA`` names, or else from ``../shared/data`` beside the repository.
"""

import gzip
import lzma
import os
import pathlib
import shutil

REPO = pathlib.Path(__file__).resolve().parent.parent
SPONZA = 'crytek_sponza/crytek_sponza.obj.xz'
DRAGON = 'stanford_dragon/dragon_vrip_res2.ply.gz'
BUNNY = 'stanford_bunny/bun_zipper.ply'


def data_directory():
    if 'LAMBERT_BAKE_DATA' in os.environ:
        return pathlib.Path(os.environ['LAMBERT_BAKE_DATA'])
    return REPO.parent / 'shared' / 'data'


def import_mesh_file(path, scratch):
    """Import an OBJ or PLY (``.xz`` and ``.gz`` are unpacked into ``scratch`` first);
    returns the new objects."""
    import bpy
    path = pathlib.Path(path)
    opener = {'.xz': lzma.open, '.gz': gzip.open}.get(path.suffix)
    if opener:
        unpacked = pathlib.Path(scratch) / path.stem
        with opener(path) as source, open(unpacked, 'wb') as target:
            shutil.copyfileobj(source, target)
        path = unpacked
    before = set(bpy.data.objects)
    if path.suffix == '.obj':
        bpy.ops.wm.obj_import(filepath=str(path))
    else:
        bpy.ops.wm.ply_import(filepath=str(path))
    return [obj for obj in bpy.data.objects if obj not in before]
