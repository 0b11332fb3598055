# SPDX-License-Identifier: GPL-3.0-or-later
"""What the comparison keeps in the scene's settings (``scene.lambert_bake``): the list of
methods to compare, and the last run's results."""

from ...kernels.methods import MethodSpec, paper_comparison
from .files import REPORT_JSON


def listed_specs(settings):
    """The method list as MethodSpecs; a list never filled is the paper's."""
    if not settings.compare_methods_filled:
        return paper_comparison()
    return [MethodSpec(item.method, item.table_size, item.rounding) for item in settings.compare_methods]


def fill_method_list(settings):
    """Give a list never filled its entries (the paper's), so that it can be edited."""
    if settings.compare_methods_filled:
        return
    for spec in paper_comparison():
        item = settings.compare_methods.add()
        item.method, item.table_size, item.rounding = spec.method, spec.table_size, spec.rounding
    settings.compare_methods_filled = True
    # (No methods on the PropertyGroups: the bpy 4.2 module crashes at exit after
    # unregistering a PropertyGroup class that defines one.)


def record_results(settings, folder, report):
    """Keep the report's path and the figures the panel and the side-by-side labels show."""
    settings.last_compare_report = str(folder / REPORT_JSON)
    settings.compare_results.clear()
    for entry in report['methods']:
        result = settings.compare_results.add()
        result.label, result.attribute = entry['label'], entry['attribute']
        result.kernel_ms, result.mvl_per_s = entry['kernel_ms_median'], entry['mvl_per_s']
        result.eq6_percent, result.mean_error = entry['image_eq6_percent'], entry['vertex_mean_abs_error']
