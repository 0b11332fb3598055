# SPDX-License-Identifier: GPL-3.0-or-later
"""Test setup: the repository is loaded as the package ``lambert_bake`` under the bpy module.

Tests that need the third-party meshes of ``../shared/data`` skip when it is absent,
unless ``LAMBERT_BAKE_REQUIRE_DATA=1`` (set by CI), which turns the skip into a failure.
Where the data is looked for: ``scripts/shared_data.py``.
"""

import os
import pathlib
import sys
import tempfile

import pytest

REPO = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / 'scripts'))
# The add-on writes its shipped presets into Blender's user folder: the tests' own, not yours.
os.environ.setdefault('BLENDER_USER_RESOURCES', tempfile.mkdtemp(prefix="lambert-bake-user-"))

from addon_loader import load_lambert_bake  # noqa: E402
from shared_data import data_directory  # noqa: E402

DATA = data_directory()
lambert_bake = load_lambert_bake()


def shared_data(relative):
    """Path of a file in the shared test data, or a skip (a failure under CI) when absent."""
    path = DATA / relative
    if not path.exists():
        message = f"{path} is absent: the third-party test meshes live in ../shared/data"
        if os.environ.get('LAMBERT_BAKE_REQUIRE_DATA') == '1':
            pytest.fail(message)
        pytest.skip(message)
    return path


@pytest.fixture(scope='session')
def addon():
    """The add-on registered from the repository for the whole session."""
    lambert_bake.register()
    yield lambert_bake
    lambert_bake.unregister()


@pytest.fixture
def scene(addon):
    """A new empty file (with a window, so undo works) and its scene.  Its bakes have no
    shadows, so that tests of the light model see the light alone; shadow tests turn them on."""
    import bpy
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    bpy.context.scene.lambert_bake.shadows = False
    return bpy.context.scene
