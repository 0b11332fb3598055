# SPDX-License-Identifier: GPL-3.0-or-later
"""The performance run works and writes its report (its figures are not judged here)."""

import json
import subprocess
import sys

import bpy
import pytest

from conftest import REPO


def test_quick_benchmark_writes_its_report(tmp_path):
    if not hasattr(bpy.utils, 'expose_bundled_modules'):
        pytest.skip("the plot is written with OpenImageIO, which this bpy module does not expose")
    done = subprocess.run([sys.executable, str(REPO / 'benchmarks' / 'bench.py'), '--quick', '--kernel-vertices',
                           '20000', '--rounds', '1', '--out', str(tmp_path)], capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    report = json.loads((tmp_path / 'bench.json').read_text())
    methods = {row['method'] for row in report['kernels']}
    assert {'REFERENCE', 'SQRT_TABLE 21', 'INTEGRATED 2001', 'FAST_RSQRT'} <= methods
    assert {row['lights'] for row in report['kernels']} == {1, 4, 16}
    assert all(row['mvl_per_s'] > 0 and row['times_floor'] > 0 for row in report['kernels'])
    assert set(report['profiles']) == {'REFERENCE', 'SQRT_TABLE 2001', 'INTEGRATED 2001', 'FAST_RSQRT'}
    meshes = {row['mesh'] for row in report['end_to_end']}
    assert {"grid 10,000", "grid 1,000,000"} <= meshes
    assert all(row['first_bake_ms'] > 0 and row['floor_ms'] > 0 and row['live_hz'] > 0 for row in report['end_to_end'])
    shadows = report['shadows']
    assert shadows['live']["grid 100,000"] > 0
    if "Crytek Sponza" in meshes:
        sponza = shadows['sponza']
        assert sponza['rays'] > sponza['vertices'] and sponza['first_bake_ms'] > sponza['unshadowed_first_bake_ms'] > 0
        assert shadows['live']["Crytek Sponza"] > 0
    assert report['world']['memory']['vertices'] == 100_000 and report['world']['memory']['peak_mb'] > 0
    assert len(report['targets']) >= 21
    assert (tmp_path / 'bench.md').read_text().startswith("# Lambert Bake performance")
    assert (tmp_path / 'bench_scaling.png').stat().st_size > 10_000
