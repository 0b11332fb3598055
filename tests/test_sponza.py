# SPDX-License-Identifier: GPL-3.0-or-later
"""A real mesh no one here made: the Crytek Sponza (393 objects), the paper's scene."""

import bpy
import numpy as np
import pytest

from conftest import shared_data
from helpers import add_light, read_colors, select_only
from shared_data import SPONZA, import_mesh_file

METHODS = [('REFERENCE', 2001), ('SQRT_TABLE', 21), ('SQRT_TABLE', 201), ('SQRT_TABLE', 2001),
           ('INTEGRATED', 21), ('INTEGRATED', 201), ('INTEGRATED', 2001)]


@pytest.fixture(scope='module')
def sponza(tmp_path_factory, addon):
    path = shared_data(SPONZA)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    objects = import_mesh_file(path, tmp_path_factory.mktemp('sponza'))
    bpy.context.scene.lambert_bake.shadows = False   # the methods, on the light alone
    # The model is in centimetres: a point light in the atrium and a sun through its roof.
    add_light('POINT', "Atrium", location=(0.0, 0.0, 400.0), energy=2.0e7)
    add_light('SUN', "Sky", target=(0.3, 0.1, -1.0), energy=3.0)
    add_light('SPOT', "Gallery", location=(-900.0, 300.0, 600.0), target=(0.0, 0.0, 0.0),
              energy=5.0e7, spot_size=1.2)
    select_only(*objects)
    for method, size in METHODS:
        bpy.ops.lambert_bake.bake(method=method, table_size=size, attribute_name=f"{method}_{size}")
    return objects


def concatenated(objects, name):
    return np.concatenate([read_colors(obj.data, name)[:, :3] for obj in objects])


def test_sponza_is_whole(sponza):
    assert len(sponza) == 393
    assert sum(len(obj.data.vertices) for obj in sponza) == 145_205


@pytest.mark.parametrize('method,size', METHODS)
def test_every_method_gives_finite_light(sponza, method, size):
    colors = concatenated(sponza, f"{method}_{size}")
    assert np.all(np.isfinite(colors))
    assert colors.min() >= 0.0 and np.mean(colors > 0.0) > 0.5


def test_integrated_2001_within_a_tenth_of_a_percent(sponza):
    reference = concatenated(sponza, "REFERENCE_2001")
    integrated = concatenated(sponza, "INTEGRATED_2001")
    relative = np.mean(np.abs(integrated - reference)) / np.mean(reference)
    assert relative < 0.001, relative


@pytest.mark.parametrize('method', ['SQRT_TABLE', 'INTEGRATED'])
def test_error_falls_as_the_table_grows(sponza, method):
    reference = concatenated(sponza, "REFERENCE_2001")
    errors = [np.mean(np.abs(concatenated(sponza, f"{method}_{size}") - reference)) for size in (21, 201, 2001)]
    assert errors[0] > errors[1] > errors[2], errors


@pytest.fixture(scope='module')
def joined_sponza(tmp_path_factory, addon):
    """The Sponza joined into one mesh (Cycles prepares a scene per baked object), Cycles set up."""
    path = shared_data(SPONZA)
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    objects = import_mesh_file(path, tmp_path_factory.mktemp('sponza'))
    select_only(*objects)
    bpy.ops.object.join()
    # Plain diffuse: the model's textures (alpha-masked leaves, bump maps) change Cycles' light.
    bpy.context.active_object.data.materials.clear()
    scene = bpy.context.scene
    scene.world = None
    scene.render.engine = 'CYCLES'
    scene.cycles.device, scene.cycles.samples = 'CPU', 1
    scene.lambert_bake.shadows = True
    return bpy.context.active_object


@pytest.mark.parametrize('kind', ['POINT', 'SUN', 'SPOT'])
def test_sponza_shadows_agree_with_cycles(joined_sponza, kind):
    """A point light in the atrium, a sun through the roof, a spot into a gallery: at least
    99 % of the clearly lit face corners lit or shadowed as Cycles has them, at most 2 % mean
    error.  (Face corners: the model is flat-shaded, and Cycles lights a vertex by averaging
    its corners, where a vertex bake lights the smooth vertex normal.)"""
    from test_shadows import agreement, cycles
    for obj in [obj for obj in bpy.data.objects if obj.type == 'LIGHT']:
        bpy.data.objects.remove(obj)
    light = {'POINT': lambda: add_light('POINT', "Atrium", location=(0.0, 0.0, 450.0), energy=6.0e6),
             'SUN': lambda: add_light('SUN', "Sky", target=(0.3, 0.1, -1.0), energy=3.0),
             'SPOT': lambda: add_light('SPOT', "Gallery", location=(-900.0, 300.0, 600.0), target=(0.0, 0.0, 0.0),
                                       energy=5.0e7, spot_size=1.2)}[kind]()
    expected = cycles(joined_sponza, [light], domain='CORNER')
    select_only(joined_sponza)
    bpy.ops.lambert_bake.bake(attribute_name="Shadowed", domain='CORNER')
    got = read_colors(joined_sponza.data, "Shadowed")[:, 0].astype(np.float64)
    bpy.ops.lambert_bake.bake(attribute_name="Unshadowed", shadows=False, domain='CORNER')
    unshadowed = read_colors(joined_sponza.data, "Unshadowed")[:, 0].astype(np.float64)
    share, error = agreement(got, expected, unshadowed)
    print(f"{kind}: {share:.2%} agreement, {error:.2%} mean error")
    assert share >= 0.99 and error <= 0.02, (share, error)
