# SPDX-License-Identifier: GPL-3.0-or-later
"""Shade vertices with one method and a list of lights, chunk by chunk.

Arrays are laid out as structure of arrays: positions and normals are (3, N), one
contiguous row per component, because numpy runs fastest on contiguous rows.  Every
temporary lives in a ``Workspace`` sized to one chunk, allocated once per ``Shader``,
so temporary memory stays bounded whatever the mesh size.
"""

from types import SimpleNamespace

import numpy as np

DEFAULT_CHUNK_SIZE = 65536

# Buffer name -> rows; 0 means a flat buffer.  Each group also has ``index``, for table indices.
_VERTEX_BUFFERS = {'p': 3, 'n': 3, 'n_unit': 3, 'acc': 3, 'weighted': 3,
                   'len_n': 0, 'key_n': 0, 'root_n': 0, 'cos': 0, 'tmp': 0}
_LIGHT_BUFFERS = {'r': 3, 'r_scaled': 3, 'cone': 3,
                  'rr': 0, 'key': 0, 'root': 0, 'att': 0, 'mask': 0, 'cone_len': 0, 'tmp': 0}


class _Buffers:
    def __init__(self, layout, size, dtype):
        self.arrays = {name: np.empty((rows, size) if rows else size, dtype)
                       for name, rows in layout.items()}
        self.arrays['index'] = np.empty(size, np.intp)

    def head(self, count):
        """Views of the first ``count`` elements, for the last, shorter chunk."""
        return SimpleNamespace(**{name: array[..., :count] for name, array in self.arrays.items()})


class Workspace:
    """Per-vertex buffers, the buffers of a positional light (chunk-sized) and of a
    directional light (one element: its vector is the same for every vertex)."""

    def __init__(self, chunk_size, dtype):
        self.dtype = np.dtype(dtype)
        self.chunk_size = chunk_size
        self.vertex = _Buffers(_VERTEX_BUFFERS, chunk_size, self.dtype)
        self.positional = _Buffers(_LIGHT_BUFFERS, chunk_size, self.dtype)
        self.directional = _Buffers(_LIGHT_BUFFERS, 1, self.dtype).head(1)


def _check_inputs(positions, normals):
    if positions.ndim != 2 or positions.shape[0] != 3 or positions.shape != normals.shape:
        raise ValueError(f"positions and normals must both be (3, N), not {positions.shape} and {normals.shape}")


class Shader:
    """One method and a set of lights, ready to shade any number of meshes.

    The lights' constants are prepared once, and one workspace of at most a chunk is
    reused from mesh to mesh.
    """

    def __init__(self, kernel, lights, intensity=1.0, ambient=(0.0, 0.0, 0.0),
                 chunk_size=DEFAULT_CHUNK_SIZE):
        self.kernel = kernel
        self.dtype = kernel.dtype
        self.lights = [light.prepare(self.dtype, intensity) for light in lights]
        self.ambient = np.asarray(ambient, self.dtype)
        self.chunk_size = chunk_size
        self._workspace = None

    def _workspace_for(self, count):
        size = min(self.chunk_size, count)
        if self._workspace is None or self._workspace.chunk_size < size:
            self._workspace = Workspace(size, self.dtype)
        return self._workspace

    def shade(self, positions, normals, out=None):
        """Lambert lighting of N points: RGBA rows (N, 4) in the kernel's dtype.

        ``rgb = intensity * sum over lights of (light rgb * falloff * max(alpha, 0)) + ambient``,
        alpha from the kernel (one of the registry's methods); alpha is 1.
        """
        _check_inputs(positions, normals)
        count = positions.shape[1]
        if out is None:
            out = np.empty((count, 4), self.dtype)
        if count == 0:
            return out
        workspace = self._workspace_for(count)
        for start in range(0, count, self.chunk_size):
            stop = min(start + self.chunk_size, count)
            _shade_chunk(positions[:, start:stop], normals[:, start:stop], self.lights, self.kernel,
                         workspace, self.ambient, out[start:stop])
        return out


def shade(positions, normals, lights, kernel, intensity=1.0, ambient=(0.0, 0.0, 0.0),
          out=None, chunk_size=DEFAULT_CHUNK_SIZE):
    """Shade one set of points; see ``Shader.shade``."""
    return Shader(kernel, lights, intensity, ambient, chunk_size).shade(positions, normals, out)


def _shade_chunk(positions, normals, lights, kernel, workspace, ambient, out):
    count = positions.shape[1]
    vw = workspace.vertex.head(count)
    if positions.dtype != workspace.dtype:
        positions = _cast(positions, vw.p)
        normals = _cast(normals, vw.n)
    kernel.prepare(normals, vw)
    acc = vw.acc
    if not lights:
        acc.fill(0.0)
    for number, light in enumerate(lights):
        lw = workspace.positional.head(count) if light.positional else workspace.directional
        r, rr = light.light_vector(positions, lw)
        cos = kernel.cosine(normals, r, rr, vw, lw, vw.cos)
        np.maximum(cos, 0.0, out=cos)
        if light.positional:
            light.attenuate(cos, r, rr, lw)
        if number == 0:
            np.multiply(light.scale, cos, out=acc)
        else:
            acc += np.multiply(light.scale, cos, out=vw.weighted)
    # One strided write per channel: numpy copies a transposed block several times slower.
    for channel in range(3):
        np.add(acc[channel], ambient[channel], out=out[:, channel])
    out[:, 3] = 1.0


def _cast(source, buffer):
    np.copyto(buffer, source, casting='unsafe')
    return buffer
