# SPDX-License-Identifier: GPL-3.0-or-later
# Sourced by demo.sh and test.sh: `lambert_bake_python VERSION` prints the path of a Python
# that has the PyPI bpy module of that Blender version (5.3 or 4.2), creating the
# virtual environment .venv (5.3) or .venv-4.2 on first use.

# A working python3.X: pyenv's installs first (its shims fail for inactive versions), then PATH.
lambert_bake_find_python() {
    local candidate
    for candidate in $(ls -d "$HOME"/.pyenv/versions/"$1"*/bin/python 2>/dev/null | sort -V -r) \
                     "$(command -v "python$1" 2>/dev/null)"; do
        if [ -n "$candidate" ] && "$candidate" -c 'import sys' 2>/dev/null; then
            echo "$candidate"
            return 0
        fi
    done
}

lambert_bake_python() {
    local version="$1" python_version venv requirements interpreter
    case "$version" in
        5.3) python_version=3.13; venv=.venv ;;
        4.2) python_version=3.11; venv=.venv-4.2 ;;
        *) echo "unknown Blender version '$version' (use 5.3 or 4.2)" >&2; return 1 ;;
    esac
    requirements="scripts/requirements-$version.txt"
    if ! cmp -s "$requirements" "$venv/requirements.txt" 2>/dev/null; then
        interpreter=$(lambert_bake_find_python "$python_version")
        if [ -z "$interpreter" ]; then
            echo "Python $python_version not found (bpy $version needs it): install it, e.g. with pyenv" >&2
            return 1
        fi
        echo "Setting up $venv with $(basename "$requirements") and $interpreter" >&2
        rm -rf "$venv"
        "$interpreter" -m venv "$venv" >&2 || return 1
        "$venv/bin/python" -m pip install --quiet -r "$requirements" >&2 || return 1
        cp "$requirements" "$venv/requirements.txt"
    fi
    echo "$PWD/$venv/bin/python"
}
