#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Set up bpy for a Blender version (5.3 by default, or 4.2) and run the test suite on it.
# Extra arguments go to pytest.  "No tests ran" (pytest's exit 5) counts as a failure.
set -uo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh
version=5.3
case "${1:-}" in 5.3|4.2) version=$1; shift ;; esac
python=$(lambert_bake_python "$version") || exit 1
"$python" -m pytest tests "$@"
status=$?
[ "$status" -eq 5 ] && { echo "pytest ran no tests: failing" >&2; exit 1; }
exit "$status"
