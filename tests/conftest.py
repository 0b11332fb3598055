# SPDX-License-Identifier: GPL-3.0-or-later
"""Test setup: the repository is loaded as the package ``lambert_bake`` under the bpy module.

Tests that need the third-party meshes of ``../shared/data`` skip when it is absent,
unless ``LAMBERT_BAKE_REQUIRE_DATA=1`` (set by CI), which turns the skip into a failure.
"""

import importlib.util
import os
import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parent.parent
DATA = pathlib.Path(os.environ.get('LAMBERT_BAKE_DATA', REPO.parent / 'shared' / 'data'))


def _load_package():
    spec = importlib.util.spec_from_file_location(
        'lambert_bake', REPO / '__init__.py', submodule_search_locations=[str(REPO)])
    package = importlib.util.module_from_spec(spec)
    sys.modules['lambert_bake'] = package
    spec.loader.exec_module(package)
    return package


lambert_bake = sys.modules.get('lambert_bake') or _load_package()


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
    """A new empty file (with a window, so undo works) and its scene."""
    import bpy
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    return bpy.context.scene
