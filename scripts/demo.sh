#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The main job: set up bpy 5.3 if needed, bake the built-in demo scene, render it.
# Output: out/demo/demo.png and out/demo/demo.blend (or the folder given with --out).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh
python=$(lambert_bake_python 5.3)
"$python" scripts/demo.py "$@"
