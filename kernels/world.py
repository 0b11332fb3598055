# SPDX-License-Identifier: GPL-3.0-or-later
"""The world as a light, and ambient occlusion: what reaches each element from the sky.
See docs/design.md."""

from dataclasses import dataclass, field
import math

import numpy as np

from .adaptive import FIRST_SEED, Budget, bundles, is_adaptive
from .light_shapes import concentric_disk, perpendicular_frame, rotated_points
from .rays import FACTOR_DTYPE, escaping_bundles, finished, ray_chunks
from .sky import Sky, equirectangular, look_up
from .vectors import LUMINANCE

SKY_SHARE = 0.5   # of an image world's rays, those drawn from its light, for a light all in a sun


@dataclass(frozen=True, eq=False)
class World:
    """The world's radiance: ``rgb`` (colour times strength) for a uniform world, or
    ``pixels`` (H, W, 3) float32 linear, bottom row first, times ``rgb``; a direction is
    taken through ``mapping`` (3, 3) and moved by ``translation`` (3,) before the look-up
    (the texture's Mapping node).  ``signature`` names what the sampled light depends on,
    besides ``rgb``: the same signature, the same term (live relighting keeps it)."""
    name: str
    rgb: tuple
    pixels: np.ndarray = None
    mapping: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation: tuple = (0.0, 0.0, 0.0)
    signature: tuple = ()

    @property
    def uniform(self):
        return self.pixels is None

    def radiance(self, directions):
        """The image's value (3, ...) in world directions (3, ...), before ``rgb``."""
        turned = np.einsum('ij,j...->i...', self.mapping.astype(directions.dtype), directions)
        turned = turned + np.asarray(self.translation, directions.dtype).reshape((3,) + (1,) * (directions.ndim - 1))
        return look_up(self.pixels, *equirectangular(turned)).astype(directions.dtype)


@dataclass(frozen=True)
class WorldTerm:
    """The world's light at every element: ``scale (3, 1) * factors (C, N)``, C 1 (a uniform
    world: the fraction of its light that reaches each element, exactly 1 where nothing is in
    the way) or 3 (an image: each channel's mean over the samples, over the largest)."""
    scale: np.ndarray
    factors: np.ndarray

    def times(self, rgb):
        """The term of a world ``rgb`` times brighter: its colour and strength, which cast no ray."""
        return WorldTerm(self.scale * np.asarray(rgb, np.float32).reshape(3, 1), self.factors)

    def plus(self, light):
        """This term with ``light`` (3, N) float32 added (bounced light, which shades as the world does)."""
        return light_term(self.scale * self.factors.astype(np.float32) + light)


def light_term(light):
    """A WorldTerm of ``light`` (3, N) float32: each channel over its largest value."""
    peak = light.max(axis=1, keepdims=True)
    peak = np.where(peak > 0.0, peak, 1.0).astype(np.float32)
    return WorldTerm(np.ones((3, 1), np.float32) * peak, (light / peak).astype(FACTOR_DTYPE))


def cosine_directions(positions, normals, count, seed=0):
    """``count`` cosine-weighted directions about each element's normal, (3, count, k), and
    which elements face anything (a zero normal, a flattened face, faces nothing), (k,)."""
    axis, facing = _axes(normals)
    frame = (vector[:, None] for vector in _frame(axis))
    return _hemisphere(rotated_points(count, positions, seed), *frame).astype(positions.dtype, copy=False), facing


def _axes(normals):
    """Unit normals (3, k), up where a normal is zero, and which are not zero (k,)."""
    length = np.sqrt(np.einsum('ij,ij->j', normals, normals))
    facing = length > 0.0
    axis = np.where(facing, normals / np.where(facing, length, 1.0), np.array([[0.0], [0.0], [1.0]], normals.dtype))
    return axis, facing


def _frame(axis):
    """Each unit axis (3, k) with two unit vectors perpendicular to it and to each other."""
    return (*perpendicular_frame(axis), axis)


def _hemisphere(points, first, second, axis):
    """Points (2, ...) of the unit square as cosine-weighted directions (3, ...) about ``axis``,
    ``first`` and ``second`` perpendicular to it (each broadcast to the points)."""
    x, y = concentric_disk(points[0], points[1])
    z = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))
    directions = x[None] * first   # summed in place: two fewer arrays of every ray
    directions += y[None] * second
    directions += z[None] * axis
    return directions


def _means(source, samples, channels, estimate, adaptive):
    """Per element, its light (C, N) float32 from ``estimate(positions, normals, offsets,
    bundle, seed, keep)``: per ``(count, members)`` of the bundle, the members' light (C, g)
    from ``count`` rays each, the sums (g,) of their rays' values and of the squares (None:
    values 0 or 1), cast at once, and with ``keep`` what ``_lean`` needs (else None).
    ``samples`` rays each, or ``adaptive``, that many on average, as kernels/adaptive.py
    spreads them: each element's light is then its uniform bake's at its count."""
    means = np.zeros((channels, source.size), np.float32)
    if not (adaptive and is_adaptive(samples)):
        for start, stop, positions, normals, offsets, leaning, columns in ray_chunks(source, samples, True):
            (light, _, _, kept), = estimate(positions, normals, offsets, [(samples, slice(None))], 0,
                                            leaning is not None)
            means[:, start:stop] = light[:, columns]
            _lean(means[:, start:stop], leaning, columns, slice(None), kept)
            yield stop, source.size
        return means
    budget = Budget(samples, source.size, squares=channels == 3)
    first_part = budget.first / samples
    for start, stop, positions, normals, offsets, _, columns in ray_chunks(source, budget.first):
        (_, values, squares, _), = estimate(positions, normals, offsets, [(budget.first, slice(None))], FIRST_SEED,
                                            False)
        budget.observe(start, stop, positions, normals, columns, values, squares)
        yield stop * first_part, source.size
    budget.fit()
    # Chunks of several batches of rays: each count of a chunk is cast together, a batch at a time.
    for start, stop, positions, normals, offsets, leaning, columns in ray_chunks(source, max(1, samples // 4), True):
        counts = budget.counts(positions, normals, *(None if sums is None else _distinct(columns, sums[start:stop])
                                                     for sums in (budget.sums, budget.squares)))
        light = np.zeros((channels, len(counts)), np.float32)
        batches = list(bundles(counts))
        leaned = []
        for number, bundle in enumerate(batches, 1):   # a step a batch: Esc is seen between
            for (_, members), (part, _, _, kept) in zip(bundle, estimate(positions, normals, offsets, bundle, 0,
                                                                         leaning is not None)):
                light[:, members] = part
                leaned.append(_leaned(leaning, columns, members, kept))
            done = start + (stop - start) * number / len(batches)
            yield source.size * first_part + done * (1.0 - first_part), source.size
        means[:, start:stop] = light[:, columns]
        for corners, value in filter(None, leaned):
            means[:, start + corners] = value
    return means


def escaped_means(escaped, directions, leaning, columns):
    """A chunk's elements' share (1, k) float32 of a uniform world from their cosine-weighted
    rays (3, S, d) and where those escape (S, d) float32, as ``_visible_means`` gives it: a
    corner that leans from its face takes the rays that leave above it."""
    means = np.ascontiguousarray(escaped.mean(axis=0)[None][:, columns])
    _lean(means, leaning, columns, slice(None), (directions, escaped / np.float32(escaped.shape[0])))
    return means


def _lean(means, leaning, columns, members, kept):
    """Write into a chunk's ``means`` (C, k) the light of its corners that lean from their
    faces (``rays._leaning``), from the rays they share with their vertex (``_leaned``)."""
    leaned = _leaned(leaning, columns, members, kept)
    if leaned is not None:
        means[:, leaned[0]] = leaned[1]


def _leaned(leaning, columns, members, kept):
    """(the chunk's leaning corners whose rays are among ``members``' (l,), their light (1, l)):
    each ray of their vertex's that leaves above the corner's face, the others bring nothing.
    ``kept``: the members' rays (3, m, g) and each ray's light where it escapes (m, g)."""
    if leaning is None or kept is None:
        return None
    lean, faces = leaning
    corners = np.flatnonzero(lean)
    column = corners if isinstance(columns, slice) else columns[corners]
    if not isinstance(members, slice):   # where each corner's vertex is among the members, or -1
        where = np.full(int(max(column.max(), members.max())) + 1, -1)
        where[members] = np.arange(len(members))
        column = where[column]
        chosen = column >= 0
        corners, column, faces = corners[chosen], column[chosen], faces[:, chosen]
    directions, brought = kept
    above = np.einsum('il,iml->ml', faces, directions[:, :, column]) > 0.0
    return corners, np.einsum('ml,ml->l', brought[:, column], above.astype(np.float32))[None]


def _distinct(columns, values):
    """Per source element values (k,) of a chunk as its distinct elements' (d,), float64."""
    if isinstance(columns, slice):
        return np.array(values, np.float64)
    distinct = np.zeros(int(columns.max()) + 1)
    distinct[columns] = values   # repeats of an element have its values
    return distinct


def _visible_means(source, occlusion, samples, reach, adaptive, below_faces=False):
    """Per element, the mean of V over cosine-weighted rays ``reach`` long, (1, N) float32;
    a ray below a face corner's face is 0 unless ``below_faces`` (AO's, as Cycles' AO bake)."""
    def estimate(positions, normals, offsets, bundle, seed, keep):
        rays = []
        for count, members in bundle:
            directions, facing = cosine_directions(positions[:, members], normals[:, members], count, seed)
            rays.append((members, directions, None if facing.all() else np.broadcast_to(facing, directions.shape[1:])))
        escaping = escaping_bundles(positions, normals, offsets, rays, reach, occlusion)
        keep = keep and not below_faces
        return [(escaped.mean(axis=0)[None], escaped.sum(axis=0), None,
                 (directions, escaped / np.float32(count)) if keep else None)
                for (count, _), (_, directions, _), escaped in zip(bundle, rays, escaping)]
    return (yield from _means(source, samples, 1, estimate, adaptive and occlusion is not None))


def _image_means(source, world, occlusion, samples, reach, adaptive):
    """Per element, the image world's light (3, N) float32 (see the module)."""
    sky = Sky.of(world)

    def estimate(positions, normals, offsets, bundle, seed, keep):
        """Each ray's value: its light's luminance as an estimate alone."""
        rays = [_image_rays(sky, positions[:, members], normals[:, members], count, seed) for count, members in bundle]
        escaping = escaping_bundles(positions, normals, offsets, [
            (members, directions, cast) for (_, members), (_, directions, _, cast, _) in zip(bundle, rays)],
            reach, occlusion)
        # Every ray counts, below a corner's face too: Cycles takes part of that light from an
        # image (docs/accuracy.md).
        return [(*_image_sum(world, sky, *ray, escaped, count), None)
                for (count, _), ray, escaped in zip(bundle, rays, escaping)]
    return (yield from _means(source, samples, 3, estimate, adaptive and occlusion is not None))


def _image_rays(sky, positions, normals, count, seed):
    """An element's ``count`` rays (3, S, k): the first cosine-drawn, the rest from the sky;
    with their axis (3, k), cosines (S, k), which are cast (S, k) and how many cosine-drawn."""
    drawn = count - int(count * SKY_SHARE * sky.concentration) if sky is not None else count
    axis, facing = _axes(normals)
    points = rotated_points(count, positions, seed)
    directions = _hemisphere(points[:, :drawn], *(vector[:, None] for vector in _frame(axis)))
    if drawn < count:
        directions = np.concatenate([directions, sky.sample(*points[:, drawn:])], axis=1)
    cosines = np.einsum('ik,isk->sk', axis, directions)
    return axis, directions, cosines, (cosines > 0.0) & facing, drawn


def _image_sum(world, sky, axis, directions, cosines, cast, drawn, escaping, count):
    """The light (3, k) the rays bring, and the sums (k,) of the rays' values and of their
    squares (``_image_means``).  An open element sums its blocked rays' light, any other its
    escaping rays': only those rays are looked up."""
    open_ = escaping[:drawn].mean(axis=0) >= 0.5 if sky is not None else np.zeros(axis.shape[1], bool)
    counted = np.where(open_, cast - escaping, escaping) > 0.0
    sample, element = np.nonzero(counted)
    light = np.zeros((3,) + counted.shape, np.float32)
    light[:, sample, element] = (world.radiance(directions[:, sample, element])
                                 * _weights(cosines[sample, element], directions[:, sample, element], sky, drawn,
                                            count))
    summed = light.sum(axis=1)
    if open_.any():
        summed[:, open_] = np.maximum(sky.unoccluded(axis[:, open_]) - summed[:, open_], 0.0)
    values = np.einsum('i,isk->sk', LUMINANCE.astype(np.float32), light) * np.float32(count)
    return summed, values.sum(axis=0), (values * values).sum(axis=0)


def _weights(cosines, directions, sky, drawn, samples):
    """Each sample's weight (S, k): ``(cos / pi) / sum over techniques of count * density``,
    the balance heuristic; 1 / samples when every direction is cosine-drawn."""
    if drawn == samples:
        return np.float32(1.0 / samples)
    cosine_density = np.maximum(cosines, 0.0) / np.float32(math.pi)
    total = drawn * cosine_density + (samples - drawn) * sky.density(directions)
    return np.where(total > 0.0, cosine_density / np.where(total > 0.0, total, 1.0), 0.0).astype(np.float32)


def _open_sky(source):
    """Per element, the share (1, N) float32 of a uniform world that reaches it with nothing in
    the way: 1 where it faces anything, ``(1 + cos)/2`` where its normal leans from its face
    by that cosine (the sky above a plane seen from a surface tilted to it), else 0."""
    means = np.zeros((1, source.size), np.float32)
    for start, stop, positions, normals, offsets, leaning, columns in ray_chunks(source, 1, faces=True):
        share = means[0, start:stop]
        share[normals.any(axis=0)] = 1.0
        if leaning is not None:
            lean, faces = leaning
            share[lean] = (1.0 + np.einsum('ij,ij->j', normals[:, lean], faces)) * 0.5
        yield stop, source.size
    return means


def world_term(source, world, occlusion, samples, adaptive=True):
    """The world's light at every element of ``source``, before ``world.rgb`` (a WorldTerm to
    take ``times(world.rgb)``), cast with ``occlusion`` (None: nothing in the way) at
    ``samples`` rays per element (on average, ``adaptive``: kernels/adaptive.py).  A uniform
    world's light from below a smooth face corner's face reaches nothing, as in Cycles; an
    image world's does, as Cycles lets much of it through (docs/accuracy.md)."""
    return finished(world_term_steps(source, world, occlusion, samples, adaptive))


def world_term_steps(source, world, occlusion, samples, adaptive=True):
    """``world_term`` as steps: yields ``(done, total)`` elements after each batch of rays."""
    unit = np.ones((3, 1), np.float32)
    if world.uniform:
        if occlusion is None:   # all of it reaches every element that faces anything, above its face
            means = yield from _open_sky(source)
        else:
            means = yield from _visible_means(source, occlusion, samples, occlusion.reach, adaptive)
        return WorldTerm(unit, means.astype(FACTOR_DTYPE))
    means = yield from _image_means(source, world, occlusion, samples,
                                    math.inf if occlusion is None else occlusion.reach, adaptive)
    return light_term(means)


def ambient_occlusion(source, occlusion, samples, distance):
    """Per element, the share of its cosine-weighted rays that travel ``distance`` (frame
    units) without a hit, (N,) float32: Cycles' AO bake.  Its rays are spent evenly: spread
    by a first pass they gave no less error on the Sponza (docs/performance.md)."""
    return finished(ambient_occlusion_steps(source, occlusion, samples, distance))


def ambient_occlusion_steps(source, occlusion, samples, distance):
    """``ambient_occlusion`` as steps: yields ``(done, total)`` elements after each batch of rays."""
    return (yield from _visible_means(source, occlusion, samples, min(distance, occlusion.reach), False, True))[0]
