# SPDX-License-Identifier: GPL-3.0-or-later
"""Load the repository as the package ``lambert_bake`` in a bpy session, without installing it.

Used by the demo, the benchmarks and the tests; artists install the built zip instead.
"""

import atexit
import importlib.util
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parent.parent


def load_lambert_bake(register=False):
    package = sys.modules.get('lambert_bake')
    if package is None:
        spec = importlib.util.spec_from_file_location(
            'lambert_bake', REPO / '__init__.py', submodule_search_locations=[str(REPO)])
        package = importlib.util.module_from_spec(spec)
        sys.modules['lambert_bake'] = package
        spec.loader.exec_module(package)
    if register:
        package.register()
        # The bpy 4.2 module crashes at exit while Python classes are still registered.
        atexit.register(package.unregister)
    return package
