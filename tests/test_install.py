# SPDX-License-Identifier: GPL-3.0-or-later
"""Packaging: Blender's own extension tool validates the manifest and builds the zip, which
installs, enables, bakes, and survives disable and enable cycles."""

import json
import os
import pathlib
import subprocess
import sys
import tomllib
import zipfile

import bpy
import pytest

from conftest import REPO, lambert_bake

EXTENSION_TOOL = pathlib.Path(bpy.utils.system_resource('SCRIPTS')) / 'addons_core' / 'bl_pkg' / 'cli' / 'blender_ext.py'


def run_tool(*arguments):
    done = subprocess.run([sys.executable, str(EXTENSION_TOOL), *arguments], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


@pytest.fixture(scope='module')
def built_zip(tmp_path_factory):
    out = tmp_path_factory.mktemp('dist')
    run_tool('build', '--source-dir', str(REPO), '--output-dir', str(out))
    (path,) = out.glob('lambert_bake-*.zip')
    return path


def test_manifest_is_valid_and_complete():
    assert "Success" in run_tool('validate', str(REPO))
    manifest = tomllib.loads((REPO / 'blender_manifest.toml').read_text())
    assert manifest['schema_version'] == "1.0.0"
    assert manifest['id'] == "lambert_bake" and manifest['name'] == "Lambert Bake"
    assert manifest['type'] == "add-on" and manifest['blender_version_min'] == "4.2.0"
    assert manifest['license'] == ["SPDX:GPL-3.0-or-later"]
    assert manifest['tagline'] and manifest['tags']
    assert "disk" in manifest['permissions']['files']


def test_zip_holds_the_add_on_and_nothing_else(built_zip):
    names = zipfile.ZipFile(built_zip).namelist()
    assert {'blender_manifest.toml', '__init__.py', 'operators/bake.py', 'kernels/methods.py',
            'panels/sidebar.py', 'LICENSE', 'README.md'} <= set(names)
    for excluded in ('tests/', 'benchmarks/', 'scripts/', '.ci/', 'docs/', '.git', '__pycache__'):
        assert not any(name.startswith(excluded) or f'/{excluded}' in name for name in names), excluded
    top_level = {name.split('/')[0] for name in names}
    assert top_level == {'blender_manifest.toml', '__init__.py', 'cli.py', 'translations.py', 'LICENSE', 'README.md',
                         'kernels', 'engine', 'operators', 'panels'}, top_level


def test_installed_copy_bakes_and_registers_cleanly(built_zip, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / 'user'))
    repository = tmp_path / 'repository'
    repository.mkdir()
    done = subprocess.run([sys.executable, str(REPO / 'tests' / 'installed_session.py'), str(built_zip),
                           str(repository)], capture_output=True, text=True, env=env, timeout=300)
    lines = [line for line in done.stdout.splitlines() if line.startswith("REPORT ")]
    assert done.returncode == 0 and lines, done.stdout[-3000:] + done.stderr[-3000:]
    report = json.loads(lines[-1].removeprefix("REPORT "))
    assert report['enabled']
    assert pathlib.Path(report['module_file']).is_relative_to(repository)
    assert report['bake'][0] == ['FINISHED'] and report['bake'][1] > 0.0
    assert report['bake_after_cycles'] == report['bake']
    assert report['preferred'] == ["FromPreferences", 2]   # a new file's scene starts with the preferences
    assert report['saved_keeps'] == "LambertBake"   # a saved file, opened again, keeps what it has
    enabled = report['first_enabled']
    expected = {cls.__name__ for cls in lambert_bake.classes}
    assert set(enabled['types']) == expected
    assert enabled['properties'] == ['Scene.lambert_bake']
    # Enabled, the add-on adds one depsgraph handler, the engine's one owner of changes (engine/scene/changes.py).
    assert enabled['handlers']['depsgraph_update_post'] == report['before']['handlers']['depsgraph_update_post'] + 1
    assert enabled['handlers']['load_post'] > report['before']['handlers']['load_post']
    for cycle in report['cycles']:
        assert cycle['disabled']['types'] == report['before']['types'] == []
        assert cycle['disabled']['properties'] == report['before']['properties']
        assert cycle['disabled']['handlers'] == report['before']['handlers']
        assert cycle['disabled']['operators'] == []
        assert cycle['enabled'] == enabled


def test_shared_data_lives_beside_the_repository_or_where_the_environment_says(monkeypatch, tmp_path):
    from shared_data import data_directory
    monkeypatch.delenv('LAMBERT_BAKE_DATA', raising=False)
    assert data_directory() == REPO.parent / 'shared' / 'data'
    monkeypatch.setenv('LAMBERT_BAKE_DATA', str(tmp_path))
    assert data_directory() == tmp_path
