# SPDX-License-Identifier: GPL-3.0-or-later
"""Shade a geometry source with one method and a list of lights, chunk by chunk: ``Shader``
and its per-thread ``Workspace``.  See docs/design.md."""

from concurrent.futures import ThreadPoolExecutor
import os
from types import SimpleNamespace

import numpy as np

from .geometry import WorldArrays
from .lights import NotRepresentable

# Large enough that the Python between numpy calls, which holds the GIL, is a small share
# of the work (threads scale better), small enough for the workspaces to stay tens of MB.
DEFAULT_CHUNK_SIZE = 131072

# Buffer name -> rows; 0 means a flat buffer.  Each group also has ``index``, for table
# indices.  The fill buffers are float32 whatever the kernel's dtype: they hold the
# world-space geometry, which a float64 kernel reads through its cast buffers.
_FILL_BUFFERS = {'p': 3, 'n': 3, 'f': 3, 'scratch': 0}
_CAST_BUFFERS = {'p': 3, 'n': 3}
_VERTEX_BUFFERS = {'n_unit': 3, 'acc': 3, 'weighted': 3,
                   'len_n': 0, 'key_n': 0, 'root_n': 0, 'value': 0, 'tmp': 0}
_LIGHT_BUFFERS = {'r': 3, 'r_scaled': 3, 'cone': 3,
                  'rr': 0, 'key': 0, 'root': 0, 'falloff': 0, 'mask': 0, 'cone_len': 0, 'tmp': 0}


def available_threads():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def world_arrays(source, chunk_size=DEFAULT_CHUNK_SIZE):
    """The whole source in its frame, as WorldArrays: for work that shades the same
    geometry many times (a comparison), paying the transform once."""
    positions = np.empty((3, source.size), np.float32)
    normals = np.empty((3, source.size), np.float32)
    faces = np.empty((3, source.size), np.float32) if getattr(source, 'leaning', False) else None
    size = max(1, min(chunk_size, source.size))
    buffers = SimpleNamespace(rows=np.empty((size, 3), np.float32), scratch=np.empty(size, np.float32))
    for start in range(0, source.size, chunk_size):
        stop = min(start + chunk_size, source.size)
        buffers.p, buffers.n = positions[:, start:stop], normals[:, start:stop]
        source.fill(start, stop, buffers)
        if faces is not None:
            buffers.f = faces[:, start:stop]
            source.faces(start, stop, buffers)
    return WorldArrays(positions, normals, source.frame, faces=faces)


class _Buffers:
    def __init__(self, layout, size, dtype):
        self.dtype = dtype
        self.arrays = {name: np.empty((rows, size) if rows else size, dtype)
                       for name, rows in layout.items()}
        self.arrays['index'] = np.empty(size, np.intp)
        self._constants = {}

    def _constant(self, value):
        if value not in self._constants:
            self._constants[value] = np.full(self.arrays['index'].shape, value, self.dtype)
        return self._constants[value]

    def head(self, count):
        """Views of the first ``count`` elements, for the last, shorter chunk.

        ``constant(value)`` is a buffer filled with ``value``: np.maximum against an
        array runs about three times faster than against a scalar.
        """
        views = SimpleNamespace(**{name: array[..., :count] for name, array in self.arrays.items()})
        views.constant = lambda value: self._constant(value)[:count]
        return views


class Workspace:
    """One thread's buffers: the geometry of a chunk, per-vertex scratch, the buffers of a
    positional light (chunk-sized) and of a directional one (one element: its vector is
    the same for every vertex)."""

    def __init__(self, chunk_size, dtype):
        self.dtype = np.dtype(dtype)
        self.chunk_size = chunk_size
        self.fill = _Buffers(_FILL_BUFFERS, chunk_size, np.float32)
        self.rows = np.empty((chunk_size, 3), np.float32)  # gathered (k, 3) rows, sliced by the source
        self.vertex = _Buffers(_VERTEX_BUFFERS, chunk_size, self.dtype)
        # A float64 kernel reads the float32 geometry through these.
        self.cast = _Buffers(_CAST_BUFFERS, chunk_size, self.dtype) if self.dtype != np.float32 else None
        self.positional = _Buffers(_LIGHT_BUFFERS, chunk_size, self.dtype)
        self.directional = _Buffers(_LIGHT_BUFFERS, 1, self.dtype).head(1)

    def fill_buffers(self, count):
        buffers = self.fill.head(count)
        buffers.rows = self.rows
        return buffers

    def nbytes(self):
        groups = [group for group in (self.fill, self.vertex, self.positional, self.cast) if group is not None]
        return self.rows.nbytes + sum(array.nbytes for group in groups for array in group.arrays.values())


class Shader:
    """One method and a set of lights, ready to shade any number of geometry sources.

    The lights' constants are prepared once; each thread keeps one workspace of at most
    a chunk from call to call.  ``threads`` is how many threads share the chunks (0: as
    many as the machine has cores).
    """

    def __init__(self, kernel, lights, intensity=1.0, ambient=(0.0, 0.0, 0.0),
                 chunk_size=DEFAULT_CHUNK_SIZE, threads=1):
        self.kernel = kernel
        self.dtype = kernel.dtype
        self.scene_lights, self.intensity = list(lights), intensity
        self._prepared = (None, [])
        self.ambient = np.asarray(ambient, self.dtype)
        self.has_ambient = bool(np.any(self.ambient))
        self.chunk_size = int(chunk_size)
        self.threads = int(threads) or available_threads()
        self._workspaces = []

    def _workspace(self, number, count):
        size = min(self.chunk_size, count)
        while len(self._workspaces) <= number:
            self._workspaces.append(None)
        if self._workspaces[number] is None or self._workspaces[number].chunk_size < size:
            self._workspaces[number] = Workspace(size, self.dtype)
        return self._workspaces[number]

    @property
    def lights(self):
        return self._prepared[1]

    def prepared(self, frame):
        """The lights' constants in ``frame`` (kept while the frame stays), as ``shade`` uses them."""
        if self._prepared[0] != frame:
            self._prepared = (frame, [light.prepare(self.dtype, self.intensity, frame) for light in self.scene_lights])
        return self._prepared[1]

    def soft_values(self, source):
        """Per light, None (a hard light) or its closed form at each element of ``source``, (N,)
        in the kernel's dtype: the same for every method, so a comparison computes it once
        and hands it to each method's ``shade``."""
        lights = self.prepared(source.frame)
        values = [None if light.shape is None else np.empty(source.size, self.dtype) for light in lights]
        if any(value is not None for value in values):
            workspace = self._workspace(0, source.size)
            for start in range(0, source.size, self.chunk_size):
                stop = min(start + self.chunk_size, source.size)
                positions, normals = self._chunk_geometry(source, start, stop, workspace)
                for light, value in zip(lights, values):
                    if value is not None:
                        _soft_value(light, positions, normals, value[start:stop])
        return values

    def shade(self, source, out=None, factors=None, soft_values=None, world=None):
        """Lambert lighting of every element of ``source``: RGBA rows (N, 4) in the kernel's dtype.

        ``rgb = intensity * (sum over lights of (light rgb * falloff * max(alpha, 0) * factor)
        + world) + ambient``, alpha from the kernel (one of the registry's methods) for a hard
        light, a closed form for a soft one (``light_shapes``); alpha is 1.  ``factors`` holds,
        per light, None or (N,) in [0, 1]: the fraction that reaches each element (``shadows``);
        ``soft_values`` the soft lights' closed forms, when already computed (``soft_values``);
        ``world`` the world's light (``world.WorldTerm``) or None.
        Raises NotRepresentable, naming the light, where float32 cannot hold or compute a value.
        """
        lights = self.prepared(source.frame)
        none = [None] * len(lights)
        lit = list(zip(lights, factors or none, soft_values or none))
        if world is not None:   # the world is one more term of the sum, with its own scale
            lit.append((_WORLD, (world.scale * self.intensity).astype(self.dtype), world.factors))
        count = source.size
        if out is None:
            out = np.empty((count, 4), self.dtype)
        starts = list(range(0, count, self.chunk_size))
        threads = min(self.threads, len(starts))
        if threads <= 1:
            self._shade_chunks(source, out, starts, self._workspace(0, count), lit)
            return out
        workspaces = [self._workspace(number, count) for number in range(threads)]
        with ThreadPoolExecutor(threads) as pool:
            # Thread t takes chunks t, t + threads, ...: each chunk is written by one thread.
            for future in [pool.submit(self._shade_chunks, source, out, starts[number::threads], workspaces[number],
                                       lit) for number in range(threads)]:
                future.result()
        return out

    def _shade_chunks(self, source, out, starts, workspace, lit):
        # Overflow is looked for below and refused (np.errstate is per thread: set it here).
        with np.errstate(over='ignore', invalid='ignore'):
            self._shade_checked_chunks(source, out, starts, workspace, lit)

    def _shade_checked_chunks(self, source, out, starts, workspace, lit):
        for start in starts:
            stop = min(start + self.chunk_size, source.size)
            try:
                self._shade_chunk(source, start, stop, workspace, out[start:stop], lit)
                if not np.isfinite(out[start:stop]).all():
                    raise self._overflow(source, start, stop, workspace, out[start:stop], lit)
            except NotRepresentable as error:
                error.element = start + (error.element or 0)
                raise

    def _overflow(self, source, start, stop, workspace, shaded, lit):
        """The error for a chunk whose light overflowed: which light it was."""
        probe = np.empty((stop - start, 4), self.dtype)
        for terms in lit:
            self._shade_chunk(source, start, stop, workspace, probe, [terms])
            finite = np.isfinite(probe).all(axis=1)
            if not finite.all():
                return NotRepresentable("Light {light!r}: its light here exceeds the largest float32 colour (3.4e+38)",
                                        int(np.argmin(finite)), light=terms[0].name)
        finite = np.isfinite(shaded).all(axis=1)
        return NotRepresentable("Light {light!r}: together they exceed the largest float32 colour (3.4e+38)",
                                int(np.argmin(finite)), light=", ".join(light.name for light in self.lights))

    def _chunk_geometry(self, source, start, stop, workspace, with_faces=False):
        """Positions and normals of elements [start, stop), (3, k) in the kernel's dtype, and
        with ``with_faces`` their face normals (float32) or None (``MeshPieces.faces``)."""
        count = stop - start
        buffers = workspace.fill_buffers(count)
        positions, normals = source.fill(start, stop, buffers)
        if positions.dtype != self.dtype:
            cast = workspace.cast.head(count)
            positions = _cast(positions, cast.p)
            normals = _cast(normals, cast.n)
        if not with_faces:
            return positions, normals
        return positions, normals, source.faces(start, stop, buffers) if getattr(source, 'leaning', False) else None

    def _shade_chunk(self, source, start, stop, workspace, out, lit):
        """Shade elements [start, stop) with ``lit``, (light, factor, soft value) triples."""
        count = stop - start
        positions, normals, faces = self._chunk_geometry(source, start, stop, workspace, with_faces=True)
        vw = workspace.vertex.head(count)
        kernel = self.kernel
        kernel.prepare(normals, vw)
        single = len(lit) == 1 and lit[0][0] is not _WORLD
        for number, (light, factor, soft) in enumerate(lit):
            if light is _WORLD:
                value, scale = soft[:, start:stop], factor
            elif soft is not None:   # computed once for every method (``soft_values``): only read
                value = soft[start:stop]
            elif light.shape is not None:   # a soft light: its closed form, the same for every method
                value = _soft_value(light, positions, normals, vw.value)
            else:
                lw = workspace.positional.head(count) if light.positional else workspace.directional
                r, rr = light.light_vector(positions, lw)
                falloff = light.falloff(rr, lw)
                value = kernel.lambert(normals, r, rr, falloff, vw, lw, vw.value)
                light.mask(value, r, falloff, lw)
                if faces is not None:   # light from below an element's face reaches nothing, as in Cycles
                    np.multiply(value, np.einsum('ij,ij->j', faces, np.broadcast_to(r, faces.shape)) > 0.0, out=value)
            if light is not _WORLD:
                scale = light.scale
                if factor is not None:
                    value = np.multiply(value, factor[start:stop], out=vw.value)
            if single:
                self._write_single(value, scale, vw, out)
                return
            if number == 0:
                np.multiply(scale, value, out=vw.acc)
            else:
                np.add(vw.acc, np.multiply(scale, value, out=vw.weighted), out=vw.acc)
        self._write(vw.acc if lit else None, vw, out)

    def _write_single(self, value, scale, vw, out):
        """One light: each channel straight from the light's value, with no accumulator."""
        for channel in range(3):
            if self.has_ambient:
                np.multiply(value, scale[channel], out=vw.tmp)
                np.add(vw.tmp, self.ambient[channel], out=out[:, channel])
            else:
                np.multiply(value, scale[channel], out=out[:, channel])
        out[:, 3] = 1.0

    def _write(self, acc, vw, out):
        # One strided write per channel: numpy copies a transposed block several times slower.
        for channel in range(3):
            if acc is None:
                out[:, channel] = self.ambient[channel]
            else:
                np.add(acc[channel], self.ambient[channel], out=out[:, channel])
        out[:, 3] = 1.0


class _World:
    """The world's place in a ``shade`` sum: (this, its scale (3, 1), its factors (C, N))."""
    name = "the world"


_WORLD = _World()


def _soft_value(light, positions, normals, out):
    """A soft light's closed form; a zero normal (a flattened face) faces nothing."""
    return np.multiply(light.shape.value(positions, normals), normals.any(axis=0), out=out)


def _cast(source, buffer):
    np.copyto(buffer, source, casting='unsafe')
    return buffer
