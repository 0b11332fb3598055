# SPDX-License-Identifier: GPL-3.0-or-later
"""The command line for the PyPI bpy module, which has no Blender binary to take ``-c``.

    python scripts/lambert_bake.py SUBCOMMAND [FILE.blend ...] [OPTIONS]

is ``blender -b -c lambert_bake SUBCOMMAND ...`` with the add-on loaded from this repository;
both run ``lambert_bake.cli.main`` and exit with its code.  As with a Blender binary,
whatever Blender prints while it starts comes before the command's own output.
"""

import pathlib
import sys

if __name__ == '__main__':
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    from addon_loader import load_lambert_bake
    package = load_lambert_bake(register=True)
    sys.exit(package.cli.main(sys.argv[1:]))
