# SPDX-License-Identifier: GPL-3.0-or-later
"""The command line for the PyPI bpy module, which has no Blender binary to take ``-c``.

    python scripts/lambert_bake.py SUBCOMMAND [FILE.blend ...] [OPTIONS]

is ``blender -b -c lambert_bake SUBCOMMAND ...`` with the add-on loaded from this repository;
both run ``lambert_bake.cli.main`` and exit with its code.
"""

import os
import pathlib
import sys


def quiet_stdout():
    """Send what Blender prints while it starts (an $OCIO config, say) to stderr, so that
    stdout holds only the --json summary; returns how to undo it."""
    saved = os.dup(1)
    os.dup2(2, 1)

    def restore():
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
    return restore


if __name__ == '__main__':
    restore = quiet_stdout() if {'--json', '--quiet'} & set(sys.argv) else (lambda: None)
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    from addon_loader import load_lambert_bake
    package = load_lambert_bake(register=True)
    restore()
    sys.exit(package.cli.main(sys.argv[1:]))
