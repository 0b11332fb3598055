# SPDX-License-Identifier: GPL-3.0-or-later
"""The compiled benchmark's C loops compute what the numpy kernels compute: every method,
table size and rounding, in both builds and both layouts, on the same inputs, within 4 units
in the last place (the same order of operations makes them bit for bit equal here).  Skipped
without a C compiler; the add-on itself never needs one."""

import sys

import numpy as np
import pytest

from conftest import REPO

sys.path.insert(0, str(REPO / 'benchmarks'))
import compiled_bench  # noqa: E402
from lambert_bake.kernels.benchmark import random_vertices  # noqa: E402
from lambert_bake.kernels.methods import MethodSpec  # noqa: E402

pytestmark = pytest.mark.skipif(compiled_bench.compiler() is None, reason="no C compiler ($CC or cc)")

SPECS = [MethodSpec('REFERENCE'), MethodSpec('FAST_RSQRT')] + [
    MethodSpec(method, size, rounding) for method in ('SQRT_TABLE', 'INTEGRATED') for size in (21, 201, 2001)
    for rounding in ('TRUNCATE', 'NEAREST')]


@pytest.fixture(scope='module')
def libraries(tmp_path_factory):
    return compiled_bench.build(tmp_path_factory.mktemp("c"))


@pytest.mark.parametrize('light', [(0.7, -2.5, 3.0), (0.1, 0.2, -0.3), (40.0, 3.0, -20.0)])
@pytest.mark.parametrize('spec', SPECS, ids=lambda spec: spec.label.replace(' ', '_'))
def test_each_c_loop_computes_what_its_numpy_kernel_computes(libraries, spec, light):
    positions, normals = random_vertices(20_000, seed=3)
    normals[:, :50] *= 0.3   # some normals not of unit length: the table methods read their keys
    expected = compiled_bench.NumpyTask(spec.build(), light, 20_000, chunk_size=4096)(positions, normals,
                                                                                      np.empty(20_000, np.float32))
    assert (expected > 0).mean() > 0.3 and (expected == 0).mean() > 0.1
    for name, library in libraries.items():
        for layout in compiled_bench.LAYOUTS:
            method = compiled_bench.CMethod(library, spec, layout)
            got = method(*method.arrays(positions, normals), light, np.empty(20_000, np.float32))
            np.testing.assert_array_max_ulp(got, expected, maxulp=4)
