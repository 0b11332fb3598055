# SPDX-License-Identifier: GPL-3.0-or-later
"""The paper's evaluation on the Crytek Sponza, through the script the README documents."""

import json
import subprocess
import sys

import bpy
import pytest

from conftest import REPO, shared_data
from shared_data import SPONZA


def test_reproduction_writes_the_papers_figures(tmp_path):
    shared_data(SPONZA)
    if not hasattr(bpy.utils, 'expose_bundled_modules'):
        pytest.skip("this bpy module (before 4.4) has no OpenImageIO to expose")
    done = subprocess.run([sys.executable, str(REPO / 'scripts' / 'reproduce_paper.py'), '--out', str(tmp_path / 'out'),
                           '--docs', str(tmp_path / 'docs')], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    (folder,) = (tmp_path / 'out').iterdir()
    report = json.loads((folder / 'report.json').read_text())
    assert report['scene']['object_count'] == 393 and report['scene']['vertices'] == 145_205
    assert report['scene']['camera'] == "Atrium Camera" and report['scene']['light_count'] == 1
    by_label = {entry['label']: entry for entry in report['methods']}
    for method in ('SQRT_TABLE', 'INTEGRATED'):
        errors = [by_label[f"{method} {size}"]['image_eq6_percent'] for size in (21, 201, 2001)]
        # The paper's finding: the error falls with each tenfold table, by 108x from 21 to 2001.
        assert errors[0] > errors[1] > errors[2] > 0.0, errors
        assert errors[0] > 50.0 * errors[2], errors
        assert by_label[f"{method} 2001"]['image_max_abs_diff'] <= 1
        assert by_label[f"{method} 21"]['image_max_abs_diff'] > 1
    assert f"| INTEGRATED 2001 | 0.0066 % | {by_label['INTEGRATED 2001']['image_eq6_percent']:.4f} % |" in done.stdout
    for name in ('contact_sheet.png', 'chart.png', 'INTEGRATED_21_mask.png', 'paper_table.md'):
        assert (tmp_path / 'docs' / name).exists(), name


def test_the_brightness_sweep_interpolates_on_log_log_axes():
    """On a power law (eq. 6 = c * brightness^2) log-log interpolation is exact."""
    sys.path.insert(0, str(REPO / 'scripts'))
    import brightness_sweep
    rows = [{'mean_8bit': brightness, 'eq6_percent': {"INTEGRATED 21": 1e-5 * brightness ** 2,
                                                      "INTEGRATED 2001": 1e-7 * brightness ** 2}}
            for brightness in (40.0, 80.0, 160.0)]
    assert brightness_sweep.crossing(rows, "INTEGRATED 21", 0.1) == pytest.approx(100.0)
    assert brightness_sweep.value_at(rows, "INTEGRATED 2001", 100.0) == pytest.approx(1e-3)
    assert brightness_sweep.crossing(rows, "INTEGRATED 21", 0.71) is None   # beyond the sweep
    assert brightness_sweep.peak(rows, "INTEGRATED 21")['mean_8bit'] == 160.0
