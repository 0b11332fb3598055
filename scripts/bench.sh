#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Speed figures (kernels and the Sponza bake against Blender's I/O floor); see benchmarks/.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh
python=$(lambert_bake_python 5.3)
"$python" benchmarks/bench_core.py "$@"
