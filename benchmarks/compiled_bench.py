# SPDX-License-Identifier: GPL-3.0-or-later
"""The paper in its own setting: its methods as compiled C loops beside numpy.

``c/lambert_methods.c`` holds the three methods and FAST_RSQRT as C functions doing, in the
same order, what the numpy kernels do for one point light (the light vector, its falloff and
the method's cosine over it).  This module builds it with the machine's C compiler, twice:
scalar, as a 2010 compiler would have made it (``-O2`` with vectorization off), and
vectorized for this CPU (``-O3 -march=native``), each in two layouts (structure of arrays,
the kernels' own, and the array of structures the paper's C++ would likely have used).  Both
builds keep C's rounding of every operation (``-ffp-contract=off``: no fused multiply-adds,
which a 2010 CPU did not have) and drop ``errno`` for square roots (``-fno-math-errno``), so
they compute exactly what numpy computes.  Without a compiler, ``build`` returns None and
the section says so.  Nothing here is part of the extension.
"""

import ctypes
import os
import pathlib
import shutil
import subprocess
import tempfile

import numpy as np

from lambert_bake.kernels.benchmark import random_vertices, round_robin_medians
from lambert_bake.kernels.geometry import WorldArrays
from lambert_bake.kernels.lights import Light
from lambert_bake.kernels.methods import MethodSpec
from lambert_bake.kernels.shading import DEFAULT_CHUNK_SIZE, Shader, Workspace

SOURCE = pathlib.Path(__file__).resolve().parent / 'c' / 'lambert_methods.c'
BUILDS = {
    'scalar': ['-O2', '-fno-tree-vectorize'],
    'vectorized': ['-O3', '-march=native'],
}
COMMON_FLAGS = ['-fno-math-errno', '-ffp-contract=off', '-shared', '-fPIC']
LAYOUTS = ('soa', 'aos')
SPECS = (MethodSpec('REFERENCE'), MethodSpec('SQRT_TABLE', 2001), MethodSpec('INTEGRATED', 2001),
         MethodSpec('FAST_RSQRT'))
LIGHT_POSITION = (0.7, -2.5, 3.0)
# Each kernel's guard against a zero vector, which the C loops take as an argument.
GUARDS = {'REFERENCE': 'smallest', 'SQRT_TABLE': 'tiny', 'INTEGRATED': 'smallest_component'}
_FLOAT_POINTER = ctypes.POINTER(ctypes.c_float)


def compiler():
    """The C compiler ($CC, else cc), or None."""
    return shutil.which(os.environ.get('CC', 'cc'))


def build(directory=None):
    """{build name: ctypes library} of the C methods, or None without a compiler."""
    cc = compiler()
    if cc is None:
        return None
    directory = pathlib.Path(directory or tempfile.mkdtemp(prefix="lambert_bake_c_"))
    libraries = {}
    for name, flags in BUILDS.items():
        target = directory / f"lambert_methods_{name}.so"
        subprocess.run([cc, *flags, *COMMON_FLAGS, '-o', str(target), str(SOURCE), '-lm'], check=True,
                       capture_output=True, text=True)
        libraries[name] = ctypes.CDLL(str(target))
    return libraries


def _pointer(array):
    return array.ctypes.data_as(_FLOAT_POINTER)


class CMethod:
    """One method's C loop in one library and layout, with its kernel's table and guard."""

    def __init__(self, library, spec, layout):
        self.kernel = spec.build()
        self.function = getattr(library, f"{spec.method.lower()}_{layout}")
        self.function.restype = None
        self.function.argtypes = [ctypes.c_int64, _FLOAT_POINTER, _FLOAT_POINTER, _FLOAT_POINTER, _FLOAT_POINTER,
                                  ctypes.c_int32, ctypes.c_float, ctypes.c_float, ctypes.c_float, _FLOAT_POINTER]
        self.layout = layout
        table = getattr(self.kernel, 'table', None)
        self.inverse_roots = np.ascontiguousarray(table.inverse_roots if table else np.zeros(1), np.float32)
        self.size = table.size if table else 1
        self.m, self.offset = (table.m, table.offset) if table else (0.0, 0.0)   # float32 in C, as in the table
        guard = GUARDS.get(spec.method)
        self.guard = float(getattr(self.kernel, guard)) if guard else 0.0

    def arrays(self, positions, normals):
        """The (3, N) positions and normals in this layout, contiguous float32."""
        if self.layout == 'aos':
            return np.ascontiguousarray(positions.T), np.ascontiguousarray(normals.T)
        return np.ascontiguousarray(positions), np.ascontiguousarray(normals)

    def __call__(self, positions, normals, light, out):
        """``out`` (N,) = the method's max(alpha, 0) / falloff; positions and normals from ``arrays``."""
        light = np.asarray(light, np.float32)
        self.function(len(out), _pointer(positions), _pointer(normals), _pointer(light), _pointer(self.inverse_roots),
                      self.size, self.m, self.offset, self.guard, _pointer(out))
        return out


class NumpyTask:
    """The same task as the C loops with a numpy kernel, chunk by chunk as a bake runs it; the
    light is prepared and the buffers made once, as a bake's shader keeps them."""

    def __init__(self, kernel, light, count, chunk_size=DEFAULT_CHUNK_SIZE):
        self.kernel, self.chunk_size = kernel, chunk_size
        self.light = Light("C", 'POINT', (1.0, 1.0, 1.0), tuple(light)).prepare(np.float32)
        self.workspace = Workspace(min(chunk_size, count), np.float32)

    def __call__(self, positions, normals, out):
        for start in range(0, len(out), self.chunk_size):
            stop = min(start + self.chunk_size, len(out))
            count = stop - start
            vw, lw = self.workspace.vertex.head(count), self.workspace.positional.head(count)
            n = normals[:, start:stop]
            self.kernel.prepare(n, vw)
            r, rr = self.light.light_vector(positions[:, start:stop], lw)
            out[start:stop] = self.kernel.lambert(n, r, rr, self.light.falloff(rr, lw), vw, lw, vw.value)
        return out


def figures(vertices=1_000_000, rounds=7, progress=print):
    """Million vertices per second of every method in every build and layout and in numpy,
    each one's ratio to REFERENCE in the same build, and numpy's REFERENCE against the
    vectorized C loop; None without a compiler."""
    with tempfile.TemporaryDirectory(prefix="lambert_bake_c_") as directory:   # loaded libraries outlive it
        libraries = build(directory)
    if libraries is None:
        progress("  compiled: no C compiler ($CC or cc): section skipped")
        return None
    positions, normals = random_vertices(vertices)
    out = np.empty(vertices, np.float32)
    runs = {}
    for spec in SPECS:
        for name, library in libraries.items():
            for layout in LAYOUTS:
                method = CMethod(library, spec, layout)
                p, n = method.arrays(positions, normals)
                runs[(spec.label, f"C {name} {layout.upper()}")] = (
                    lambda method=method, p=p, n=n: method(p, n, LIGHT_POSITION, out))
        task = NumpyTask(spec.build(), LIGHT_POSITION, vertices)
        runs[(spec.label, "numpy")] = lambda task=task: task(positions, normals, out)
        shader = Shader(spec.build(), [Light("Point", 'POINT', (100.0, 90.0, 80.0), LIGHT_POSITION)])
        rgba, source = np.empty((vertices, 4), np.float32), WorldArrays(positions, normals)
        runs[(spec.label, "numpy, the bake's shading (RGBA)")] = lambda shader=shader, rgba=rgba, source=source: (
            shader.shade(source, rgba))
    seconds = round_robin_medians(runs, rounds)
    progress("  compiled: done")
    return _table(seconds, vertices)


def _table(seconds, vertices):
    builds = list(dict.fromkeys(build for _, build in seconds))
    rows = []
    for build_name in builds:
        reference = seconds[("REFERENCE", build_name)]
        for spec in SPECS:
            time = seconds[(spec.label, build_name)]
            rows.append({'build': build_name, 'method': spec.label, 'mv_per_s': vertices / time / 1e6,
                         'vs_reference': reference / time})
    ceiling = seconds[("REFERENCE", "C vectorized SOA")]
    return {'vertices': vertices, 'rows': rows,
            'numpy_share_of_ceiling': ceiling / seconds[("REFERENCE", "numpy")],
            'bake_share_of_ceiling': ceiling / seconds[("REFERENCE", "numpy, the bake's shading (RGBA)")]}
