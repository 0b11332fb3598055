# SPDX-License-Identifier: GPL-3.0-or-later
"""What Cycles' vertex bake is, on the Sponza joined into one object under a uniform sky:
Cycles' vertex bake against the mean of its own face corners' bake at each vertex, and
Lambert Bake's vertex bake and its corners' bake averaged at each vertex, each against
Cycles' vertex bake of another seed (every sample taken).

    python benchmarks/vertex_domain.py [--samples 128] [--rays 512]

Per line: the sum over all vertices over the reference's, the mean absolute error over the
vertices above 1 % of the brightest in a third bake (its own seed), and the median ratio.
"""

import argparse
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / 'scripts'), str(HERE)]
from addon_loader import load_lambert_bake  # noqa: E402


def corner_means(mesh, values):
    """Each vertex's mean of its face corners' ``values``."""
    corner_vertices = np.empty(len(mesh.loops), np.int32)
    mesh.attributes['.corner_vert'].data.foreach_get('value', corner_vertices)
    counts = np.bincount(corner_vertices, minlength=len(mesh.vertices))
    return np.bincount(corner_vertices, values, minlength=len(mesh.vertices)) / np.maximum(counts, 1)


def compared(values, reference, judged):
    lit = judged & (reference > 0.0)
    return (f"sum {values.sum() / reference.sum():.4f}, error "
            f"{np.abs(values - reference)[judged].sum() / reference[judged].sum():.2%}, "
            f"median {np.median(values[lit] / reference[lit]):.4f}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--samples', type=int, default=128)
    parser.add_argument('--rays', type=int, default=512)
    args = parser.parse_args()
    load_lambert_bake(register=True)
    import bpy
    import world_bench
    from lambert_bake.engine import BakeSettings, bake
    from scene_bench import select
    from shadow_bench import read_red
    objects = world_bench.sponza()
    world_bench.prepare_case('uniform')
    joined = world_bench.joined(objects)
    mesh = joined[0].data
    cycles = {name: world_bench.cycles_world(joined, args.samples, 'DIFFUSE', domain, seed)[1]
              for name, domain, seed in (('reference', 'POINT', 7), ('selector', 'POINT', 8),
                                         ('vertices', 'POINT', 9), ('corners', 'CORNER', 10))}
    judged = cycles['selector'] > 0.01 * cycles['selector'].max()
    ours = {}
    for domain in ('POINT', 'CORNER'):
        select(joined)
        bake(bpy.context, BakeSettings(world_samples=args.rays, adaptive_sampling=False, domain=domain,
                                       attribute_name=f"LambertBake {domain}"))
        ours[domain] = read_red(joined, f"LambertBake {domain}")
    reference = cycles['reference']
    print(f"Sponza joined, {len(mesh.vertices):,} vertices, uniform sky; Cycles {args.samples} samples, "
          f"Lambert Bake {args.rays} rays spent evenly; against Cycles' vertex bake:")
    for label, values in (("Cycles' vertex bake, another seed", cycles['vertices']),
                          ("Cycles' corners, averaged at each vertex", corner_means(mesh, cycles['corners'])),
                          ("Lambert Bake's vertex bake", ours['POINT']),
                          ("Lambert Bake's corners, averaged at each vertex", corner_means(mesh, ours['CORNER']))):
        print(f"  {label}: {compared(values, reference, judged)}", flush=True)


if __name__ == '__main__':
    main()
