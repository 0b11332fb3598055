# SPDX-License-Identifier: GPL-3.0-or-later
"""The ray core every feature that casts shares (shadows, the world's light, ambient
occlusion): the elements' rays in bounded chunks, where they start, and which escape.
See docs/design.md."""

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable

import numpy as np

from .vectors import row_hashes

RAY_BATCH = 1 << 20   # rays at once: about 30 bytes each, so memory stays bounded
FACTOR_DTYPE = np.float16   # a fraction of light: two bytes per element, a relative precision of 5e-4


def finished(steps):
    """Run a generator of work steps (the kernels' yield ``(done, total)`` elements of their
    pass, the engine's ``(what, fraction)``) to its end, and give what it returns: the plain
    call of a steppable function."""
    while True:
        try:
            next(steps)
        except StopIteration as end:
            return end.value


def passed_on(steps, change):
    """The steps of ``steps`` passed on as ``change(step)``, giving what ``steps`` returns."""
    while True:
        try:
            step = next(steps)
        except StopIteration as end:
            return end.value
        yield change(step)


@dataclass(frozen=True)
class Occlusion:
    """A ray caster in the bake's frame: ``cast(origins (n, 3), directions (n, 3), lengths (n,))``
    float32, returns hits (n,) bool; rays go at most ``reach`` (beyond every caster)."""
    cast: Callable
    reach: float


def ray_chunks(source, count, faces=False):
    """(start, stop, positions, normals, offsets, leaning, columns) of consecutive chunks of
    ``source``, each small enough that ``count`` rays per element stay within ``RAY_BATCH``:
    the chunk's distinct elements (3, d) with where their rays start from them (3, d;
    ``_origins``), the chunk's elements that lean from their faces and those faces' normals
    (``_leaning``, or None: ``MeshPieces.faces``), and each element's column among the
    distinct ones (an index array (k,), or a whole slice when the source's elements never
    repeat).  Face corners of one vertex with one normal (on a flat face, or a smooth surface)
    draw the same rays, so they are one element to the rays when each has several: a
    flat-shaded mesh's corners then cost about its vertices' rays, a smooth one's too (each
    corner's face is applied to the shared rays after: ``world``).  ``faces``: whether to find
    the leaning elements at all (else None)."""
    chunk = max(1, min(RAY_BATCH // count, source.size))
    buffers = SimpleNamespace(p=np.empty((3, chunk), np.float32), n=np.empty((3, chunk), np.float32),
                              directions=np.empty((3, chunk), np.float32), rows=np.empty((chunk, 3), np.float32),
                              scratch=np.empty(chunk, np.float32), spacing=np.empty(chunk, np.float32),
                              f=np.empty((3, chunk), np.float32) if faces and getattr(source, 'leaning', False)
                              else None)
    for start in range(0, source.size, chunk):
        stop = min(start + chunk, source.size)
        positions, normals = source.fill(start, stop, buffers)
        offsets = source.start_offsets(start, stop, buffers, positions)
        leaning = None if buffers.f is None else _leaning(source.faces(start, stop, buffers), normals)
        if count > 1 and getattr(source, 'may_repeat', False):   # one ray costs about what finding repeats does
            *distinct, columns = distinct_elements(positions, normals, offsets)
            yield (start, stop, *distinct, leaning, columns)
        else:
            yield start, stop, positions, normals, offsets, leaning, slice(None)


def _leaning(faces, normals):
    """(which elements (3, k each) lean from their face (k,) bool, those faces' normals (3, l)),
    or None where none does."""
    leaning = np.any(faces != normals, axis=0)
    return (leaning, faces[:, leaning]) if leaning.any() else None


def distinct_elements(*arrays):
    """The distinct columns of ``arrays`` (3, k each) together, bit for bit, each array's,
    and each column's index among them (k,).  Sorted by a 64-bit hash of the values' bits
    (``row_hashes``), checked bit for bit after."""
    rows = np.ascontiguousarray(np.concatenate(arrays).T)
    _, first, columns = np.unique(row_hashes(rows), return_index=True, return_inverse=True)
    columns = columns.reshape(-1)
    if not np.array_equal(rows[first[columns]], rows):   # two elements with one hash: bytes decide
        keys = rows.view(np.dtype((np.void, rows.itemsize * rows.shape[1]))).ravel()
        _, first, columns = np.unique(keys, return_index=True, return_inverse=True)
        columns = columns.reshape(-1)
    return (*(array[:, first] for array in arrays), columns)


def escaping_rays(positions, normals, offsets, directions, lengths, shares, occlusion):
    """1 where a ray (3, S, k) with a share escapes (or nothing occludes), 0 where it hits,
    (S, k).  Rays start at ``offsets`` (3, k; ``_origins``) from their elements."""
    visible = np.ones(shares.shape, np.float32)
    if occlusion is None:
        return visible
    cast = shares > 0.0
    margins = np.sqrt(np.einsum('ij,ij->j', offsets, offsets))
    if cast.all():   # every ray (the world's, mostly): no gathering
        origins = _origins(positions[:, None, :], normals[:, None, :], offsets[:, None, :], directions)
        hits = _cast(occlusion, origins.reshape(3, -1).T, directions.reshape(3, -1).T, lengths.reshape(-1),
                     np.broadcast_to(margins, shares.shape).reshape(-1))
        return np.where(hits, 0.0, 1.0).astype(np.float32).reshape(shares.shape)
    if not cast.any():
        return visible
    sample, element = np.nonzero(cast)
    rays = directions[:, sample, element]
    origins = _origins(positions[:, element], normals[:, element], offsets[:, element], rays)
    hits = _cast(occlusion, origins.T, rays.T, lengths[sample, element], margins[element])
    visible[sample, element] = np.where(hits, 0.0, 1.0)
    return visible


def escaping_bundles(positions, normals, offsets, bundles, reach, occlusion):
    """Per bundle ``(members, directions, cast)`` (elements (g,), their rays (3, m, g) and which
    are cast (m, g) bool, or None: all), 1 where a ray escapes, 0 where it hits or is not
    cast, (m, g) float32; every ray ``reach`` long, all the bundles' cast at once."""
    if occlusion is None:
        return [np.ones(directions.shape[1:], np.float32) * (1.0 if cast is None else cast)
                for _, directions, cast in bundles]
    margins = np.sqrt(np.einsum('ij,ij->j', offsets, offsets))
    origins, rays, widths, chosen = [], [], [], []
    for members, directions, cast in bundles:
        member = np.arange(positions.shape[1])[members]
        if cast is None:   # every ray: no gathering
            chosen.append(None)
            ray = directions.reshape(3, -1)
            start = _origins(positions[:, None, member], normals[:, None, member], offsets[:, None, member],
                             directions).reshape(3, -1)
            width = np.broadcast_to(margins[member], directions.shape[1:]).reshape(-1)
        else:
            sample, element = np.nonzero(cast)
            chosen.append((sample, element))
            ray, member = directions[:, sample, element], member[element]
            start = _origins(positions[:, member], normals[:, member], offsets[:, member], ray)
            width = margins[member]
        origins.append(start)
        rays.append(ray)
        widths.append(width)
    sizes = [len(width) for width in widths]
    rays, origins, widths = (_joined(arrays) for arrays in (rays, origins, widths))
    escaped = ~_cast(occlusion, origins.T, rays.T, np.full(rays.shape[1], reach, np.float32), widths)
    escaping, done = [], 0
    for (_, directions, _), picked, size in zip(bundles, chosen, sizes):
        if picked is None:
            escaping.append(escaped[done:done + size].astype(np.float32).reshape(directions.shape[1:]))
        else:
            result = np.zeros(directions.shape[1:], np.float32)
            result[picked] = escaped[done:done + size]
            escaping.append(result)
        done += size
    return escaping


def _joined(arrays):
    """Arrays (..., n_i) end to end: a lone one as it is (a copy of a batch of rays is
    12 bytes a ray)."""
    return arrays[0] if len(arrays) == 1 else np.concatenate(arrays, axis=-1)


def _origins(positions, normals, offsets, rays):
    """Where rays (3, ...) start: at their element's offset (off its surface, and a step into
    the faces around: ``MeshPiece.fill_start_directions`` times ``geometry.ray_offsets``), on the side of
    its normal the ray leaves (along the ray where the normal is zero).  A floor's corner at
    a wall's foot lies on the wall: started off the floor alone, its rays would start on the
    wall, which stops them all; along themselves, those into the wall would start behind it
    and escape (ambient occlusion 1.9 times Cycles' on the Sponza's floor)."""
    side = np.einsum('i...,i...->...', normals, rays)   # only its sign: no unit normal needed
    lift = np.where(side < 0.0, -offsets, offsets)
    size = np.sqrt(np.einsum('i...,i...->...', offsets, offsets))
    return positions + np.where(np.any(normals != 0.0, axis=0), lift, rays * size)


def _cast(occlusion, origins, rays, lengths, margins):
    """Hits (n,) of rays (n, 3) from ``origins`` (n, 3), no longer than ``lengths`` (n,) less
    their start's ``margins`` (n,) at either end, nor than the occlusion's reach."""
    reach = np.minimum(lengths, np.float32(occlusion.reach)) - np.float32(2.0) * margins
    return occlusion.cast(np.ascontiguousarray(origins, np.float32), np.ascontiguousarray(rays, np.float32),
                          np.ascontiguousarray(np.maximum(reach, 0.0), np.float32))
