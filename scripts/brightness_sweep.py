# SPDX-License-Identifier: GPL-3.0-or-later
"""Eq. 6 against brightness: is the paper's larger eq. 6 a brighter image?

The paper's reproduction scene (``reproduce_paper.py``) with its light's power swept over
factors of two: at each power the comparison renders REFERENCE and the table methods with
21, 201 and 2001 entries and gives eq. 6 of each, beside the reference render's mean 8-bit
value.  Then, on the sweep (interpolated on log-log axes), the brightness at which the
21-entry error equals the paper's 0.71 % and the 2001-entry error there, against the
paper's 0.0066 %; and the other way round.

Usage: python scripts/brightness_sweep.py [--out DIR] [--docs DIR]
Writes DIR/sweep.json (default DIR: out/paper_sweep); with --docs, the chart
``brightness_sweep.png`` and ``brightness_sweep.md`` go there too (the README's docs/paper).
"""

import json
import math
import pathlib
import sys
import tempfile

import bpy
import numpy as np

sys.path[:0] = [str(pathlib.Path(__file__).resolve().parent), str(pathlib.Path(__file__).resolve().parent.parent
                                                                    / 'benchmarks')]
from reproduce_paper import LIGHT_POWER_W, PAPER_EQ6_PERCENT, build_scene, sponza_arguments  # noqa: E402

POWER_FACTORS = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
SIZES = (21, 201, 2001)
METHODS = ('INTEGRATED', 'SQRT_TABLE')


def sweep(folder, progress=print):
    """One row per power factor: the reference's mean 8-bit value and each method's eq. 6 (%)."""
    from lambert_bake.kernels.methods import MethodSpec
    from lambert_bake.engine import BakeSettings
    from lambert_bake.engine import compare
    from lambert_bake.engine.compare import images
    from lambert_bake.engine.compare.files import render_file
    build_scene(tempfile.mkdtemp())
    light = bpy.data.objects["Atrium Light"]
    specs = [MethodSpec('REFERENCE')] + [MethodSpec(method, size) for method in METHODS for size in SIZES]
    settings = BakeSettings.from_properties(bpy.context.scene.lambert_bake)
    rows = []
    for factor in POWER_FACTORS:
        light.data.energy = LIGHT_POWER_W * factor
        run_folder, report = compare(bpy.context, settings, specs, str(folder),
                                     keep_attributes=False, runs=1)
        reference = images.to_array(images.read_image(run_folder / render_file(specs[0])))
        eq6 = {entry['label']: entry['image_eq6_percent'] for entry in report['methods'][1:]}
        rows.append({'power_factor': factor, 'mean_8bit': float(reference[..., :3].mean()),
                     'clipped_share': float(np.mean(reference[..., :3] >= 255)), 'eq6_percent': eq6})
        progress(f"  power x{factor:g}: mean {rows[-1]['mean_8bit']:.1f}, "
                 + ", ".join(f"{label} {value:.4f} %" for label, value in eq6.items()))
    return rows


def crossing(rows, label, target):
    """The mean 8-bit value at which ``label``'s eq. 6 reaches ``target`` (log-log
    interpolation between sweep points), or None when the sweep never reaches it."""
    points = [(row['mean_8bit'], row['eq6_percent'][label]) for row in rows]
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if min(y0, y1) <= target <= max(y0, y1) and y0 > 0 and y1 > 0 and y0 != y1:
            t = (math.log(target) - math.log(y0)) / (math.log(y1) - math.log(y0))
            return math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0)))
    return None


def value_at(rows, label, brightness):
    """``label``'s eq. 6 at a mean 8-bit value, interpolated on log-log axes."""
    points = [(row['mean_8bit'], row['eq6_percent'][label]) for row in rows]
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if min(x0, x1) <= brightness <= max(x0, x1) and y0 > 0 and y1 > 0:
            t = (math.log(brightness) - math.log(x0)) / (math.log(x1) - math.log(x0))
            return math.exp(math.log(y0) + t * (math.log(y1) - math.log(y0)))
    return None


def peak(rows, label):
    """The sweep's row where ``label``'s eq. 6 is largest."""
    return max(rows, key=lambda row: row['eq6_percent'][label])


def findings(rows):
    """Per method: where its 21-entry eq. 6 meets the paper's 0.71 % and its 2001-entry error
    there, and where its 2001-entry eq. 6 meets 0.0066 % and its 21-entry error there."""
    result = {}
    for method in METHODS:
        small, large = f"{method} 21", f"{method} 2001"
        at_small = crossing(rows, small, PAPER_EQ6_PERCENT[21])
        at_large = crossing(rows, large, PAPER_EQ6_PERCENT[2001])
        top = peak(rows, small)
        result[method] = {
            'largest_eq6_21': top['eq6_percent'][small], 'eq6_2001_at_largest': top['eq6_percent'][large],
            'brightness_at_largest': top['mean_8bit'],
            'brightness_for_paper_21': at_small,
            'eq6_2001_there': value_at(rows, large, at_small) if at_small else None,
            'brightness_for_paper_2001': at_large,
            'eq6_21_there': value_at(rows, small, at_large) if at_large else None,
        }
    return result


def markdown(rows, found):
    lines = ["| light power | reference mean 8-bit | clipped channels | "
             + " | ".join(f"{method} {size}" for method in METHODS for size in SIZES) + " |",
             "|---" * (3 + len(METHODS) * len(SIZES)) + "|"]
    for row in rows:
        lines.append(f"| x{row['power_factor']:g} | {row['mean_8bit']:.1f} | {row['clipped_share']:.1%} | "
                     + " | ".join(f"{row['eq6_percent'][f'{method} {size}']:.4f} %" for method in METHODS
                                  for size in SIZES) + " |")
    lines.append("")
    for method, entry in found.items():
        lines.append(f"- {method}: " + _sentence(entry))
    return "\n".join(lines) + "\n"


def _sentence(entry):
    parts = []
    if entry['brightness_for_paper_21'] is None:
        parts.append(f"its 21-entry eq. 6 never reaches the paper's 0.71 % on the sweep: at most "
                     f"{entry['largest_eq6_21']:.4f} % (mean 8-bit value {entry['brightness_at_largest']:.1f}, "
                     f"where the 2001-entry eq. 6 is {entry['eq6_2001_at_largest']:.4f} %; paper 0.0066 %)")
    else:
        parts.append(f"its 21-entry eq. 6 is the paper's 0.71 % at a mean 8-bit value of "
                     f"{entry['brightness_for_paper_21']:.1f}, where its 2001-entry eq. 6 is "
                     f"{entry['eq6_2001_there']:.4f} % (paper: 0.0066 %)")
    if entry['brightness_for_paper_2001'] is None:
        parts.append("its 2001-entry eq. 6 never reaches the paper's 0.0066 %")
    else:
        parts.append(f"its 2001-entry eq. 6 is the paper's 0.0066 % at {entry['brightness_for_paper_2001']:.1f}, "
                     f"where its 21-entry eq. 6 is {entry['eq6_21_there']:.4f} % (paper: 0.71 %)")
    return "; ".join(parts) + "."


def chart(rows, found, path):
    """The sweep on log-log axes, with the paper's two figures marked at the brightness where
    INTEGRATED's 21-entry error meets the paper's (if the 2001 line passes its marker, one
    brightness explains both), or else where that error peaks, the sweep's best chance."""
    from lambert_bake.engine.compare.images import write_image
    from plot import log_log_plot
    series = {f"{method} {size}": [(row['mean_8bit'], row['eq6_percent'][f"{method} {size}"]) for row in rows]
              for method in METHODS for size in SIZES}
    where = found['INTEGRATED']['brightness_for_paper_21'] or peak(rows, "INTEGRATED 21")['mean_8bit']
    markers = [("paper, 21 entries", where, PAPER_EQ6_PERCENT[21], "INTEGRATED 21"),
               ("paper, 2001 entries", where, PAPER_EQ6_PERCENT[2001], "INTEGRATED 2001")]
    write_image(log_log_plot(series, "Eq. 6 against the reference render's brightness (Sponza, light power swept)",
                             "reference render's mean 8-bit value", "eq. 6, %", markers), path)


def main(argv=None):
    args = sponza_arguments(argv, __doc__.splitlines()[0], 'paper_sweep', "write the chart and the table here "
                            "(docs/paper)")
    args.out.mkdir(parents=True, exist_ok=True)
    rows = sweep(args.out)
    found = findings(rows)
    (args.out / 'sweep.json').write_text(json.dumps({'rows': rows, 'findings': found}, indent=2))
    text = markdown(rows, found)
    print(text)
    if args.docs:
        args.docs.mkdir(parents=True, exist_ok=True)
        chart(rows, found, args.docs / 'brightness_sweep.png')
        (args.docs / 'brightness_sweep.md').write_text(text)
        print(f"Chart and table written to {args.docs}")


if __name__ == '__main__':
    main()
