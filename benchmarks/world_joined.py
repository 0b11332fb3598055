# SPDX-License-Identifier: GPL-3.0-or-later
"""The world benchmark's cases on the joined Sponza only, against Cycles: what the world
section of ``scripts/bench.sh`` measures there, without the separate objects' and the memory
figures (Cycles at 1 sample on the 393 objects takes 50 to 560 s a case).

    python benchmarks/world_joined.py [uniform] [image] [ao] [--json FILE]
"""

import argparse
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / 'scripts'), str(HERE)]
from addon_loader import load_lambert_bake  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('cases', nargs='*')
    parser.add_argument('--json', type=pathlib.Path)
    args = parser.parse_args()
    load_lambert_bake(register=True)
    import world_bench
    result = {}
    for case in args.cases or list(world_bench.CASES):
        objects = world_bench.sponza()
        world_bench.prepare_case(case)
        result[case] = world_bench.joined_figures(case, objects, lambda text: print(text, flush=True))
        for side in ('ours', 'cycles'):
            for row in result[case][side]:
                print(f"    {side} {row['samples']:>4}: {row['seconds']:7.2f} s, median {row['median_ratio']:.3f}, "
                      f"error {row['error']:.2%}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))


if __name__ == '__main__':
    main()
