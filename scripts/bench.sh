#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Performance figures: kernels, end-to-end bakes and the alternatives; see benchmarks/bench.py.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh
python=$(lambert_bake_python 5.3)
"$python" benchmarks/bench.py "$@"
