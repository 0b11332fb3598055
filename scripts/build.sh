#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Validate the manifest and build dist/lambert_bake-<version>.zip with Blender's own
# extension tool, taken from the bpy module (with a Blender binary, the same is
# `blender --command extension build`).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh
python=$(lambert_bake_python 5.3)
tool=$("$python" -c "import bpy, os; print(os.path.join(bpy.utils.system_resource('SCRIPTS'), 'addons_core', 'bl_pkg', 'cli', 'blender_ext.py'))" 2>/dev/null | tail -n 1)
"$python" "$tool" validate .
mkdir -p dist
"$python" "$tool" build --source-dir . --output-dir dist
