# SPDX-License-Identifier: GPL-3.0-or-later
"""The benchmark's report: markdown tables, JSON, and the log-log scaling plot."""

import json

from lambert_bake.engine import BakeSettings
from lambert_bake.engine.compare.images import write_image
from plot import log_log_plot


def write(report, folder):
    (folder / 'bench.json').write_text(json.dumps(report, indent=2) + "\n")
    (folder / 'bench.md').write_text(markdown(report) + "\n")
    if 'end_to_end' in report:
        write_image(scaling_plot(report), folder / 'bench_scaling.png')


def scaling_plot(report):
    """Lines for the generated grids; the real meshes (many objects, or one) as marked points."""
    series, markers = {"First bake": [], "Blender I/O floor": []}, []
    for row in report['end_to_end']:
        values = [("First bake", row['first_bake_ms']), ("Blender I/O floor", row['floor_ms'])]
        values += [(f"Re-bake {label}", milliseconds) for label, milliseconds in row['rebake_ms'].items()]
        for label, milliseconds in values:
            series.setdefault(label, [])
            if row['mesh'].startswith("grid"):
                series[label].append((row['vertices'], milliseconds))
            elif label in ("First bake", "Re-bake REFERENCE"):
                markers.append((row['mesh'], row['vertices'], milliseconds, label))
    return log_log_plot(series, "End-to-end bake time, 3 lights: grids (lines), real meshes (squares)",
                        "vertices", "ms", markers)


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return lines


def markdown(report):
    machine = report['machine']
    lines = ["# Lambert Bake performance", "",
             f"{machine['cpu']}, {machine['threads']} threads; Blender {machine['blender']}, numpy {machine['numpy']}, "
             f"Python {machine['python']}. Medians of {report['rounds']} rounds, every configuration once per "
             "round.", ""]
    if 'kernels' in report:
        lines += kernel_markdown(report)
    if 'compiled' in report:
        lines += compiled_markdown(report['compiled'])
    if 'end_to_end' in report:
        lines += end_to_end_markdown(report)
    if 'shadows' in report:
        lines += shadows_markdown(report['shadows'])
    if 'world' in report:
        lines += world_markdown(report['world'])
    lines += ["", "## Targets", ""]
    lines += _table(["target", "result"], report['targets'])
    return "\n".join(lines)


def kernel_markdown(report):
    threads = report['machine']['threads']
    lines = [f"## Kernels: {report['kernel_vertices']:,} vertices, float32", "",
             "M vertex-lights/s, and in brackets the time as a multiple of the numpy floor (read positions and "
             "normals, write RGBA float32) measured in the same rounds.", ""]
    methods = list(dict.fromkeys(row['method'] for row in report['kernels']))
    header = ["method"] + [f"{lights} {kind.lower()}{'s' if lights > 1 else ''}, {t} thread{'s' if t > 1 else ''}"
                           for kind in ('POINT', 'SUN') for lights in (1, 4, 16) for t in sorted({1, threads})]
    rows = []
    for method in methods:
        cells = [method]
        for kind in ('POINT', 'SUN'):
            for lights in (1, 4, 16):
                for t in sorted({1, threads}):
                    row = next(r for r in report['kernels'] if (r['method'], r['kind'], r['lights'], r['threads'])
                               == (method, kind, lights, t))
                    cells.append(f"{row['mvl_per_s']:.0f} ({row['times_floor']:.1f}x)")
        rows.append(cells)
    lines += _table(header, rows)
    reference = {(r['kind'], r['lights'], r['threads']): r['mvl_per_s'] for r in report['kernels']
                 if r['method'] == 'REFERENCE'}
    lines += ["", "Speed relative to REFERENCE (same lights and threads):", ""]
    ratio_rows = []
    for method in methods[1:]:
        cells = [method]
        for kind in ('POINT', 'SUN'):
            for lights in (1, 16):
                row = next(r for r in report['kernels'] if (r['method'], r['kind'], r['lights'], r['threads'])
                           == (method, kind, lights, 1))
                cells.append(f"{row['mvl_per_s'] / reference[(kind, lights, 1)]:.2f}x")
        ratio_rows.append(cells)
    lines += _table(["method", "1 point", "16 points", "1 sun", "16 suns"], ratio_rows)
    speedups = [r['thread_speedup'] for r in report['kernels'] if r['threads'] == threads and threads > 1]
    if speedups:
        lines += ["", f"Threads: {threads} threads run {min(speedups):.2f}x to {max(speedups):.2f}x as fast as one "
                  "(every method and light set)."]
    lines += ["", "## Per-pass profiles: 1 point light, 1 thread", ""]
    for method, profile in report['profiles'].items():
        lines += [f"**{method}**: {profile['total_ms']:.2f} ms in all (timing each call adds a little).", ""]
        lines += _table(["ms", "share", "ns/vertex", "function", "pass"],
                        [[f"{row['ms']:.2f}", f"{row['share']:.0%}", f"{row['ns_per_element']:.2f}",
                          row['function'], f"`{row['line']}`"] for row in profile['lines']])
        lines.append("")
    return lines


def compiled_markdown(compiled):
    """The methods as compiled C loops beside numpy (``compiled_bench``), or why not."""
    lines = ["## The methods compiled: C loops beside numpy, 1 point light, 1 thread", ""]
    if compiled is None:
        return lines + ["No C compiler ($CC or cc) on this machine: not measured.", ""]
    builds = list(dict.fromkeys(row['build'] for row in compiled['rows']))
    methods = list(dict.fromkeys(row['method'] for row in compiled['rows']))
    cell = {(row['build'], row['method']): row for row in compiled['rows']}
    lines += _table(["build"] + [f"{method}: M vertices/s (vs REFERENCE)" for method in methods],
                    [[build] + [f"{cell[(build, method)]['mv_per_s']:.0f} ({cell[(build, method)]['vs_reference']:.2f}x)"
                                for method in methods] for build in builds])
    lines += ["", f"{compiled['vertices']:,} vertices. C scalar: `-O2 -fno-tree-vectorize`; C vectorized: `-O3 "
              "-march=native`; both `-fno-math-errno -ffp-contract=off` (the same roundings as numpy: the outputs "
              "are equal). SOA: the kernels' x, y, z arrays; AOS: x, y, z per vertex. numpy: the method's kernel on "
              "the same task, chunk by chunk as a bake runs it; the bake's shading adds the colour and writes RGBA.",
              f"numpy's REFERENCE runs at {compiled['numpy_share_of_ceiling']:.0%} of the vectorized C loop's speed "
              f"(the bake's whole shading at {compiled['bake_share_of_ceiling']:.0%}).", ""]
    return lines


def end_to_end_markdown(report):
    lines = ["## End to end, 3 hard lights (point, sun, spot), no shadows", ""]
    lines += _table(["mesh", "objects", "vertices", "first bake ms", "Blender I/O floor ms", "first / floor",
                     "re-bake ms (REFERENCE)", "re-bake ms (SQRT_TABLE 2001 / INTEGRATED 2001 / FAST_RSQRT)",
                     "live Hz", "peak temporary MB"],
                    [[row['mesh'], row['objects'], f"{row['vertices']:,}", f"{row['first_bake_ms']:.1f}",
                      f"{row['floor_ms']:.1f}", f"{row['first_vs_floor']:.2f}", f"{row['rebake_ms']['REFERENCE']:.1f}",
                      " / ".join(f"{row['rebake_ms'][label]:.1f}" for label in list(row['rebake_ms'])[1:]),
                      f"{row['live_hz']:.0f}", f"{row['temporary_mb']:.1f}"] for row in report['end_to_end']])
    lines += ["", "## Blend and channel modes, re-bake ms (ratio to a plain re-bake)", ""]
    modes = list(report['end_to_end'][0]['modes_ms']) if report['end_to_end'] else []
    lines += _table(["mesh"] + modes, [[row['mesh']] + [
        f"{row['modes_ms'][mode]:.1f} ({row['modes_ms'][mode] / row['modes_ms']['plain']:.2f})" for mode in modes]
        for row in report['end_to_end']])
    alternatives = report.get('alternatives')
    if alternatives:
        lines += ["", "## Alternatives on the Crytek Sponza, same lights", ""]
        rows = [["mathutils loop (per vertex, Python)",
                 f"{alternatives['loop_compute_us_per_vertex']:.1f} us/vertex computing and "
                 f"{alternatives['loop_write_us_per_vertex']:.1f} us/vertex writing, over "
                 f"{alternatives['loop_vertices_run']:,} vertices; {alternatives['loop_sponza_ms']:.0f} ms for the "
                 "whole model (extrapolated)", f"{alternatives['loop_vs_first_bake']:.0f}x",
                 f"{alternatives['loop_vs_rebake']:.0f}x"]]
        if 'cycles_ms' in alternatives:
            rows.append(["Cycles DIFFUSE/DIRECT bake, 1 sample", f"{alternatives['cycles_ms']:.0f} ms",
                         f"{alternatives['cycles_vs_first_bake']:.0f}x", f"{alternatives['cycles_vs_rebake']:.0f}x"])
        lines += _table(["alternative", "time", "Lambert Bake faster by (first bake)", "(re-bake)"], rows)
        lines += ["", f"The loop's computing part alone against the REFERENCE kernel with the same three lights: "
                  f"{alternatives['loop_compute_vs_kernel']:.0f}x."]
    return lines


def shadows_markdown(shadows):
    lines = ["", "## Shadows", ""]
    sponza = shadows.get('sponza')
    if sponza:
        lines += _hard_lights_markdown(sponza)
    if shadows.get('soft'):
        lines += _soft_lights_markdown(shadows['soft'])
    lines += ["", "Live relighting with shadows, the same three lights, the point light moving (its shadows "
              "cast again each time, the others' kept):", ""]
    lines += _table(["mesh", "Hz"], [[name, f"{hz:.1f}"] for name, hz in shadows['live'].items()])
    return lines


def _hard_lights_markdown(sponza):
    first = sponza['first_bake_ms']
    lines = [f"Crytek Sponza, {sponza['objects']} objects, {sponza['vertices']:,} vertices, {sponza['lights']} hard "
             f"lights (point, sun, spot): {sponza['rays']:,} shadow rays.", ""]
    rows = [["Lambert Bake, first bake with shadows", f"{first:.0f}", ""],
            ["Lambert Bake, first bake without shadows", f"{sponza['unshadowed_first_bake_ms']:.0f}", ""],
            ["Lambert Bake, re-bake with shadows", f"{sponza['rebake_ms']:.0f}", ""]]
    for key, label in (('cycles_separate_ms', f"Cycles, 1 sample, the {sponza['objects']} objects"),
                       ('cycles_joined_ms', "Cycles, 1 sample, joined into one object")):
        if key in sponza:
            rows.append([label, f"{sponza[key]:.0f}", f"{sponza[key] / first:.1f}x"])
    lines += _table(["bake", "ms", "Lambert Bake's first bake faster by"], rows)
    joined = sponza.get('joined')
    if joined:
        lines += ["", f"At equal error, the joined Sponza in face corners ({joined['corners']:,}); the error "
                  "against Cycles' three one-light bakes at 1 sample, summed (exact for hard lights: "
                  f"{joined['exact_cycles_ms']:.0f} ms in all):", ""]
        rows = [[f"Cycles, all lights, {row['samples']} sample{'s' if row['samples'] > 1 else ''}",
                 f"{row['seconds'] * 1000.0:.0f}", f"{row['error']:.2%}"] for row in joined['cycles']]
        rows.append(["Lambert Bake, shadows", f"{joined['ours_ms']:.0f}", f"{joined['ours_error']:.2%}"])
        rows.append([f"Cycles at Lambert Bake's error ({_samples(joined)})", f"{joined['equal_error_ms']:.0f}",
                     f"{joined['ours_error']:.2%}"])
        lines += _table(["bake", "ms", "error"], rows)
        lines += ["", f"Lambert Bake is {joined['speedup']:.1f}x faster than Cycles at equal error."]
    return lines


def _samples(row):
    approximate = "beyond the measured counts" if row['equal_error_extrapolated'] else "interpolated"
    return f"{row['equal_error_samples']:.1f} samples, {approximate}"


def _soft_lights_markdown(soft):
    counts = [row['samples'] for row in soft[0]['cycles']]
    ours = [row['samples'] for row in soft[0]['ours']]
    lines = ["", f"Soft lights, one at a time, on the Stanford bunny on a floor ({soft[0]['elements']:,} vertices): "
             f"ms and, in brackets, the error against Cycles at {soft[0]['reference_samples']} samples.", ""]
    header = (["light"] + [f"Lambert Bake, {count} samples" for count in ours]
              + [f"Cycles, {count}" for count in counts] + ["Cycles at Lambert Bake's error", "faster by"])
    rows = []
    for row in soft:
        cells = [row['light']]
        cells += [f"{entry['seconds'] * 1000.0:.0f} ({entry['error']:.2%})" for entry in row['ours'] + row['cycles']]
        cells += [f"{row['equal_error_ms']:.0f} ({_samples(row)})", f"{row['speedup']:.1f}x"]
        rows.append(cells)
    lines += _table(header, rows)
    return lines


def world_markdown(world):
    lines = ["", "## World light and ambient occlusion", ""]
    if 'plane' in world:
        lines += _plane_markdown(world['plane'])
    for case in world.get('cases', {}).values():
        lines += _world_case_markdown(case)
    memory = world['memory']
    lines += ["", f"Memory: a first bake of a {memory['vertices']:,}-vertex grid under a uniform sky at the default "
              f"samples took {memory['seconds']:.0f} s and {memory['temporary_mb']:.0f} MB of temporary memory "
              f"beyond the geometry it keeps ({memory['kept_mb']:.0f} MB) and its output ({memory['output_mb']:.0f} "
              f"MB); peak {memory['peak_mb']:.0f} MB. Blender's own allocations (the casters' mesh, its ray-casting "
              f"tree, the ray mesh) raised the process's peak by {memory['process_peak_growth_mb']:.0f} MB."]
    return lines


def _plane_markdown(plane):
    cases = list(plane.values())
    counts = [row['samples'] for row in cases[0]['ours']]
    lines = ["The floor under a cube (625 vertices) against Cycles at 1024 samples: median ratio, error, and in "
             "brackets the error less the reference's noise (stated in the last column).", ""]
    rows = [[label] + [f"{row['median_ratio']:.3f}, {row['error']:.2%} ({row['error_less_noise']:.2%})"
                       for row in case['ours']] + [f"{case['reference_noise']:.2%}"]
            for label, case in zip(("uniform sky", "sky image", "AO"), cases)]
    return lines + _table(["world"] + [f"{count} samples" for count in counts] + ["Cycles' noise"], rows) + [""]


def _world_case_markdown(case):
    separate = {row['samples']: row['seconds'] for row in case['separate']}
    lines = [f"Crytek Sponza, {case['label']}: against Cycles at {case['reference_samples']} samples on the Sponza "
             f"joined, in face corners ({case['corners']:,}; {case['reference_ms'] / 1000.0:.0f} s), "
             f"whose own noise is about {case['reference_noise']:.2%}; the errors include it, and are given with it "
             f"taken out in quadrature. Cycles at 1 sample on the {case['objects']} separate objects: "
             f"{case['cycles_separate_ms'] / 1000.0:.1f} s.", ""]
    rows = [[f"Lambert Bake, {row['samples']} samples", f"{row['seconds'] * 1000.0:.0f}",
             f"{separate[row['samples']] * 1000.0:.0f}", f"{row['median_ratio']:.3f}", f"{row['error']:.2%}",
             f"{row['error_less_noise']:.2%}"] for row in case['ours']]
    rows += [[f"Cycles, {row['samples']} sample{'s' if row['samples'] > 1 else ''}", f"{row['seconds'] * 1000.0:.0f}",
              "", f"{row['median_ratio']:.3f}", f"{row['error']:.2%}", f"{row['error_less_noise']:.2%}"]
             for row in case['cycles']]
    rows.append([f"Cycles at Lambert Bake's default error ({_samples(case)})", f"{case['equal_error_ms']:.0f}", "", "",
                 "", ""])
    lines += _table(["bake", "ms, joined (corners)", f"ms, {case['objects']} objects (vertices)", "median ratio", "error",
                     "error less noise"], rows)
    lines += ["", f"At equal error, Lambert Bake's default is {case['speedup']:.1f}x faster than Cycles.", ""]
    if 'judged_share' in case:
        default = next(row for row in case['ours'] if row['samples'] == BakeSettings.world_samples)
        lines += [f"Judged: the {case['judged_share']:.1%} of corners above 1 % of the maximum in another Cycles bake "
                  f"(its own seed), so that no one's noise chooses them; over them the default's mean is "
                  f"{default['mean_ratio']:.3f} times Cycles'.", ""]
    if 'materials' in case:
        means = ", ".join(f"{name.split('_', 1)[-1]} {row['ratio']:.3f}"
                          for name, row in sorted(case['materials'].items()) if row['reference_mean'] > 0.0)
        lines += [f"Per material, the default's mean over Cycles' mean (whole means): {means}.", ""]
    return lines
