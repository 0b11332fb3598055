# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison's reports: ``report.json``, ``report.md`` and the chart."""

import json
import math
import os
import pathlib
import platform
import statistics

import bpy
import numpy as np

from . import figures, images
from .files import CHART, CONTACT_SHEET, REPORT_JSON, REPORT_MD, absdiff_file, mask_file, render_file, write_text

END_TO_END = "geometry read and moved to world space (once, shared by every method) + kernel + attribute write"


def scene_facts(plan, geometry, settings, resolution, anti_aliasing, camera):
    return {
        'file': bpy.data.filepath or None,
        'objects': [target.obj.name for target in plan.targets],
        'object_count': len(plan.targets),
        'vertices': geometry.source.output_size,
        'domain': settings.domain,
        'shadows': settings.shadows,
        'shadow_samples': settings.shadow_samples,
        'lights': [{'name': light.name, 'type': light.kind} for light in plan.lights],
        'light_count': len(plan.lights),
        'world': plan.world.name if plan.world else None,
        'world_samples': settings.world_samples,
        'bounces': settings.bounces,
        'surfaces_light': plan.surfaces_light,
        'resolution': list(resolution),
        'anti_aliasing': anti_aliasing,
        'camera': camera,
    }


def cpu_name():
    try:
        for line in pathlib.Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def environment(openimageio_version):
    return {'blender': bpy.app.version_string, 'numpy': np.__version__, 'openimageio': openimageio_version,
            'python': platform.python_version(), 'cpu': cpu_name(), 'cores': os.cpu_count(),
            'system': platform.platform()}


def method_entries(measured, vertex_lights):
    """One dict per method, with the keys the report promises."""
    reference_ms = statistics.median(measured[0].kernel_ms)
    entries = []
    for run in measured:
        kernel_ms = statistics.median(run.kernel_ms)
        difference = run.difference
        entries.append({
            'method': run.spec.method,
            'table_size': run.spec.table_size if run.spec.uses_table else None,
            'rounding': run.spec.rounding if run.spec.uses_table else None,
            'label': run.spec.label,
            'attribute': run.attribute,
            'kernel_ms_median': kernel_ms,
            'end_to_end_ms_median': statistics.median(run.end_to_end_ms),
            'kernel_ms_runs': run.kernel_ms,
            'mvl_per_s': vertex_lights / (kernel_ms / 1000.0) / 1e6,
            'speed_vs_reference': reference_ms / kernel_ms,
            'vertex_mean_abs_error': run.vertex_mean_abs_error,
            'vertex_max_abs_error': run.vertex_max_abs_error,
            'image_eq6_percent': difference.eq6_percent,
            'differing_pixel_fraction': difference.differing_fraction,
            'image_max_abs_diff': difference.max_abs_diff,
            'psnr_db': difference.psnr_db,
            'render_file': render_file(run.spec),
            'absdiff_file': absdiff_file(run.spec),
            'mask_file': mask_file(run.spec),
        })
    return entries


def chart(entries):
    """Speed (million vertex-lights per second) and eq. 6 error per method, as two bar charts."""
    rows = [(entry['label'], entry['method'], entry['mvl_per_s'], f"{entry['mvl_per_s']:.1f}",
             entry['image_eq6_percent'], f"{entry['image_eq6_percent']:.4f}%") for entry in entries]
    return figures.bar_chart(rows, "M vertex-lights/s (kernel)", "Image error, paper eq. 6 (%)")


def finite_or_null(value):
    """``value`` with every float that is not finite made None: JSON has no NaN or infinity."""
    if isinstance(value, dict):
        return {key: finite_or_null(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_null(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def strict_json(value):
    """JSON that every strict parser reads: no bare NaN or Infinity."""
    return json.dumps(finite_or_null(value), indent=2, allow_nan=False)


def write_reports(folder, scene, measured, read_ms, visibility_ms, runs, factor, openimageio_version):
    vertex_lights = scene['vertices'] * scene['light_count']
    report = {
        'scene': scene,
        'environment': environment(openimageio_version),
        'measurement': {'kernel_runs': len(measured[0].kernel_ms), 'end_to_end_runs': runs,
                        'kernel_timing': "median, the methods timed in turn, round after round",
                        'geometry_read_ms': read_ms, 'end_to_end': END_TO_END,
                        'visibility_ms': visibility_ms,
                        'visibility': "shadows, the world's light, soft lights' samples and closed forms, computed once and "
                                      "shared by every method; in no kernel or end-to-end time",
                        'vertex_error': "absolute, linear RGB, against REFERENCE in float64",
                        'image_error': "8-bit RGB renders against the REFERENCE render",
                        'absdiff_scale': factor},
        'methods': method_entries(measured, vertex_lights),
        'files': {'contact_sheet': CONTACT_SHEET, 'chart': CHART, 'markdown': REPORT_MD},
    }
    images.write_image(chart(report['methods']), folder / CHART)
    write_text(folder / REPORT_JSON, strict_json(report))
    write_text(folder / REPORT_MD, markdown(report))
    return report


def _number(value, digits):
    return "identical" if value is None else f"{value:.{digits}f}"


def markdown(report):
    scene, environment_, measurement = report['scene'], report['environment'], report['measurement']
    lines = [
        "# Lambert Bake comparison", "",
        f"{scene['object_count']} objects, {scene['vertices']:,} {scene['domain'].lower()} elements, "
        f"{scene['light_count']} lights{' and the world ' + repr(scene['world']) if scene['world'] else ''}; renders {scene['resolution'][0]} x {scene['resolution'][1]}, "
        f"anti-aliasing {scene['anti_aliasing']}, camera: {scene['camera'] or 'temporary, framed on the selection'}.",
        f"Blender {environment_['blender']}, numpy {environment_['numpy']}, OpenImageIO "
        f"{environment_['openimageio']}, {environment_['cpu']} ({environment_['cores']} cores).", "",
        "| method | kernel ms | end to end ms | M vertex-lights/s | speed vs reference | vertex mean error "
        "| vertex max error | eq. 6 % | differing pixels | max diff | PSNR dB |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for entry in report['methods']:
        lines.append(
            f"| {entry['label']} | {entry['kernel_ms_median']:.2f} | {entry['end_to_end_ms_median']:.2f} "
            f"| {entry['mvl_per_s']:.1f} | {entry['speed_vs_reference']:.2f} | {entry['vertex_mean_abs_error']:.3g} "
            f"| {entry['vertex_max_abs_error']:.3g} | {entry['image_eq6_percent']:.4f} "
            f"| {entry['differing_pixel_fraction']:.4%} | {entry['image_max_abs_diff']} "
            f"| {_number(entry['psnr_db'], 1)} |")
    lines += [
        "", f"Kernel times are medians of {measurement['kernel_runs']} runs, the methods timed in turn round after "
        f"round; end-to-end times are medians of {measurement['end_to_end_runs']} runs of "
        f"{measurement['end_to_end']} (the read took {measurement['geometry_read_ms']:.1f} ms). Shadows "
        f"({'on' if scene['shadows'] else 'off'}, {scene['shadow_samples']} samples per soft light): "
        f"{measurement['visibility']}, {measurement['visibility_ms']:.1f} ms.",
        *([f"Light from the meshes' surfaces ({scene['bounces']} bounces, and what emissive materials give) is in "
           "every method's bake alike, computed once with the exact cosine: the methods change only the direct "
           "light of the lights."] if scene['surfaces_light'] else []),
        f"Vertex error: {measurement['vertex_error']}. Image error: {measurement['image_error']}; eq. 6 is the "
        "paper's: the sum over pixels and channels of |reference - method|, divided by 3 x pixels, as a "
        "percentage of 255.",
        f"`*_absdiff.png` are the absolute differences times {measurement['absdiff_scale']}; `*_mask.png` are "
        "white wherever any channel differs from the reference (the paper's Figure 2).", "",
        f"![contact sheet]({report['files']['contact_sheet']})", "", f"![chart]({report['files']['chart']})",
    ]
    return "\n".join(lines)
