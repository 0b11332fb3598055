# SPDX-License-Identifier: GPL-3.0-or-later
"""Bounced light: what the casters' surfaces give back of the light they receive, carried by
rays that keep what they hit.  See docs/design.md.

Cycles' Diffuse bake with its Indirect pass, without the Color pass, gives an element
``sum over its rays of albedo(hit) * D(hit) / rays`` for cosine-weighted rays, ``D`` being
the hit side's own bake (direct light and its bounces, the same units).  Here ``D`` is known
at the casters' triangle corners (``CasterSurfaces.points``), each corner on the side a ray
hit, and interpolated across the triangle by the hit's barycentric weights."""

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .emitters import Emitters
from .geometry import INWARD_STEP, WorldArrays
from .rays import _origins, distinct_elements, passed_on, ray_chunks
from .sky import bilinear
from .world import cosine_directions, escaped_means

MISSED = -1   # a kept ray's face where it hit nothing; a back side's is -(face + 2)
MAX_BOUNCES = 8
BOUNCE_SEED = 7   # not the world's own rays' seed (0); under a uniform sky these are its rays at the elements


@dataclass(frozen=True)
class HitCaster:
    """Rays that say what they hit: ``cast(origins (n, 3), directions (n, 3), lengths (n,))``
    float32 returns (faces (n,) int32, ``MISSED`` where nothing, weights (n, 2) float32 of the
    face's second and third corners at the hit), as ``Occlusion`` does for hits alone."""
    cast: Callable
    reach: float


class SurfaceParts:
    """The casters' triangles as they are read, mesh by mesh (``append``), then ``joined``."""

    def __init__(self):
        self.parts = []
        self.textures = []   # images (H, W, 3) linear, as triangles name them

    def append(self, corners, normals, albedo, textures, uvs, emission, closed):
        self.parts.append((corners, normals, albedo, textures, uvs, emission, closed))

    @property
    def size(self):
        return sum(len(corners) for corners, *_ in self.parts)

    def joined(self):
        """One CasterSurfaces of every part, in their order."""
        if not self.parts:
            empty = np.zeros((0, 3, 3), np.float32)
            return CasterSurfaces(empty, empty, empty, np.zeros(0, np.int32), np.zeros((0, 3, 2), np.float32),
                                  np.zeros((0, 3), np.float32), np.zeros(0, bool))
        return CasterSurfaces(*(np.concatenate(arrays) for arrays in zip(*self.parts)), self.textures)


@dataclass
class CasterSurfaces:
    """Every caster triangle in the bake's frame: its corners (T, 3, 3), their unit shading
    normals (T, 3, 3) and albedo (T, 3, 3) linear, which of ``images`` (H, W, 3) it is
    coloured by at its corners' UVs (T, 3, 2), times the albedo (T,; -1: none), the
    radiance it emits (T, 3), and whether it belongs to a closed mesh (T,; ``Emitters``)."""
    corners: np.ndarray
    normals: np.ndarray
    albedo: np.ndarray
    textures: np.ndarray
    uvs: np.ndarray
    emission: np.ndarray
    closed: np.ndarray
    images: list = ()

    def __post_init__(self):
        edges = self.corners[:, [1, 2]] - self.corners[:, [0, 0]]
        self.face_normals = np.cross(edges[:, 0], edges[:, 1]).astype(np.float32)
        sides = self.corners[:, [1, 2, 0]] - self.corners
        self.edge_lengths = np.sqrt(np.einsum('tci,tci->tc', sides, sides)).mean(axis=1).astype(np.float32)
        # A corner's point: one per position and normal, so that triangles around share its nodes.
        _, _, columns = distinct_elements(np.ascontiguousarray(self.corners.reshape(-1, 3).T, np.float32),
                                          np.ascontiguousarray(self.normals.reshape(-1, 3).T, np.float32))
        self.corner_points = columns.reshape(-1, 3).astype(np.int32)
        self.varied = np.any(self.albedo != self.albedo[:, :1], axis=(1, 2))   # (T,): its corners' albedo differ
        self.points = int(columns.max()) + 1 if len(columns) else 0
        self.emitters = Emitters.of(self.corners, self.emission, self.closed)

    @property
    def size(self):
        return len(self.corners)

    @property
    def textured(self):
        return bool(len(self.images))

    def albedo_at(self, faces, weights):
        """The albedo (n, 3) float32 at hits on ``faces`` (n,) with barycentric ``weights`` (n, 3)."""
        albedo = self.albedo[faces, 0]   # interpolated only on triangles whose corners differ
        if self.varied.any():
            hit = np.flatnonzero(self.varied[faces])
            albedo[hit] = np.einsum('nc,nci->ni', weights[hit], self.albedo[faces[hit]])
        textures = self.textures[faces]
        for number, pixels in enumerate(self.images):
            hit = np.flatnonzero(textures == number)
            if len(hit):
                u, v = np.einsum('nc,nci->in', weights[hit], self.uvs[faces[hit]])
                height, width = pixels.shape[:2]
                albedo[hit] *= bilinear(pixels, u * width - 0.5, v * height - 0.5, wrap=True).T
        return albedo

    @property
    def nbytes(self):
        return sum(array.nbytes for array in (self.corners, self.normals, self.albedo, self.textures, self.uvs,
                                              self.emission, self.closed,
                                              self.face_normals, self.edge_lengths, self.corner_points,
                                              self.varied))


def kept_faces(faces, directions, surfaces):
    """Each ray's face (n,) int32 as kept: ``MISSED``, the face, or ``-(face + 2)`` where the
    ray (directions (n, 3)) meets its back (the side lit is the one the ray sees)."""
    hit = faces >= 0
    facing = np.einsum('ij,ij->i', surfaces.face_normals[faces[hit]], directions[hit])
    kept = faces.copy()
    kept[np.flatnonzero(hit)[facing > 0.0]] = -(faces[hit][facing > 0.0] + 2)
    return kept


@dataclass
class KeptRays:
    """Rays from a chunk of elements, what each hit: ``faces`` (S, k) int32 (``kept_faces``),
    ``weights`` (2, S, k) float16 (the hit's barycentric weights of the face's second and third
    corners), and each element's column among the chunk's distinct ones (``ray_chunks``)."""
    start: int
    stop: int
    faces: np.ndarray
    weights: np.ndarray
    columns: object
    albedo: np.ndarray = None   # (n, 3) float16 at the hits, where images colour the casters

    @property
    def nbytes(self):
        columns = 0 if isinstance(self.columns, slice) else self.columns.nbytes
        return self.faces.nbytes + self.weights.nbytes + columns + (0 if self.albedo is None else self.albedo.nbytes)

    def hits(self, surfaces):
        """(sample, element) of the rays that hit, their kept faces and barycentric weights (n, 3),
        and the albedo (n, 3) there."""
        sample, element = np.nonzero(self.faces != MISSED)
        faces = self.faces[sample, element]
        second, third = (self.weights[axis, sample, element].astype(np.float32) for axis in range(2))
        weights = np.stack([1.0 - second - third, second, third], axis=1)
        albedo = self.albedo.astype(np.float32) if self.albedo is not None else \
            surfaces.albedo_at(np.where(faces <= -2, -faces - 2, faces), weights)
        return sample, element, faces, weights, albedo


def gather_steps(source, caster, surfaces, samples, sky=None):
    """Cast ``samples`` cosine-weighted rays from every element of ``source`` and keep what
    they hit (a ``KeptRays`` per chunk), as steps yielding ``(done, total)`` elements; into
    ``sky`` (1, N) float32, when given, the share of a uniform world the rays see
    (``world.escaped_means``): the world's rays are then these."""
    kept = []
    for start, stop, positions, normals, offsets, leaning, columns in ray_chunks(source, samples, sky is not None):
        directions, facing = cosine_directions(positions, normals, samples, BOUNCE_SEED)
        origins = _origins(positions[:, None, :], normals[:, None, :], offsets[:, None, :], directions)
        margins = np.sqrt(np.einsum('ij,ij->j', offsets, offsets))
        lengths = np.broadcast_to(np.maximum(np.float32(caster.reach) - 2.0 * margins, 0.0), directions.shape[1:])
        rays = np.ascontiguousarray(directions.reshape(3, -1).T)
        faces, weights = caster.cast(np.ascontiguousarray(origins.reshape(3, -1).T, np.float32), rays,
                                     np.ascontiguousarray(lengths.reshape(-1), np.float32))
        facing = np.broadcast_to(facing, directions.shape[1:]).reshape(-1)
        if sky is not None:
            escaped = ((faces == MISSED) & facing).astype(np.float32).reshape(directions.shape[1:])
            sky[:, start:stop] = escaped_means(escaped, directions, leaning, columns)
        faces = np.where(facing, faces, MISSED)
        rays_kept = KeptRays(start, stop, kept_faces(faces.astype(np.int32), rays, surfaces).reshape(
            directions.shape[1:]), weights.T.astype(np.float16).reshape((2,) + directions.shape[1:]), columns)
        if surfaces.textured:   # looked up once: a moved light looks up nothing
            rays_kept.albedo = rays_kept.hits(surfaces)[4].astype(np.float16)
        kept.append(rays_kept)
        yield stop, source.size
    return kept


# A hit triangle is cut into cells that about COARSE_HITS of the rays that first find it hit
# each; where its nodes' light disagrees by more than DISAGREE of their brightest (a shadow's
# edge), about HITS_PER_CELL each; its sides into at most MOST_CUTS parts (1,024 cells).
COARSE_HITS = 128
HITS_PER_CELL = 16
DISAGREE = 0.2
MOST_CUTS = 32


def _cuts(hits, per_cell):
    """A side's cuts: about ``per_cell`` of its ``hits`` in each of its cuts^2 cells."""
    return np.clip(np.ceil(np.sqrt(hits / per_cell)), 1, MOST_CUTS).astype(np.int32)


def _lattice_size(cuts):
    return (cuts + 1) * (cuts + 2) // 2


def _slot(a, b, cuts):
    """The lattice point (a, b) of a triangle cut ``cuts`` times (a + b <= cuts) among its
    ``(cuts + 1)(cuts + 2) / 2``, row by row of a."""
    return a * (cuts + 1) - a * (a - 1) // 2 + b


class Nodes:
    """The points bounced light is known at, on the side of a caster triangle that rays hit,
    numbered as rays find them: the lattice of each hit triangle, cut so that about
    ``COARSE_HITS`` of the rays that first find it hit each cell, then ``refine``d where the
    light disagrees (its corners, on that side, shared with the triangles around:
    ``CasterSurfaces.corner_points``).  A hit's light is interpolated between its cell's three
    nodes; nodes of a lattice cut again stay, out of use."""

    def __init__(self, surfaces):
        self.surfaces = surfaces
        sides = 2 * surfaces.size
        self.cuts = np.zeros(sides, np.int32)                  # face * 2 + back -> its cuts (0: no nodes yet)
        self.hits = np.zeros(sides, np.int64)                  # -> the rays that found it, when it was cut
        self.first_slot = np.zeros(sides, np.int64)            # -> its lattice's first slot in ``slots``
        self.slots = np.zeros(0, np.int64)                     # lattice slot -> node
        self.corner_nodes = np.full(2 * surfaces.points, -1, np.int64)   # point * 2 + back
        self.faces = np.zeros(0, np.int64)                     # node -> face * 2 + back
        self.lattice = np.zeros((0, 2), np.float32)            # node -> its barycentric weights of corners 2 and 3

    @property
    def size(self):
        return len(self.faces)

    @property
    def nbytes(self):
        return sum(array.nbytes for array in (self.cuts, self.hits, self.first_slot, self.slots, self.corner_nodes,
                                              self.faces, self.lattice))

    def add(self, kept, per_cell=COARSE_HITS):
        """Give nodes to the triangle sides the ``kept`` rays (KeptRays) hit that have none,
        about ``per_cell`` hits a cell; returns the new nodes' indices."""
        hits = np.zeros(len(self.cuts), np.int64)
        for rays in kept:
            hits += np.bincount(_sides(rays.faces[rays.faces != MISSED]), minlength=len(self.cuts))
        sides = np.flatnonzero((hits > 0) & (self.cuts == 0))
        hits = hits[sides]
        self.hits[sides] = hits
        first = self.size
        if len(sides):
            self._add_lattices(sides, _cuts(hits, per_cell))
        return np.arange(first, self.size)

    def refine(self, light):
        """Cut again, about ``HITS_PER_CELL`` hits a cell, the sides whose nodes' ``light``
        (n, 3; every node's) disagrees by more than ``DISAGREE`` of their brightest; returns the
        new nodes' indices."""
        sides = np.flatnonzero(self.cuts > 0)
        finer = _cuts(self.hits[sides], HITS_PER_CELL)
        sides, finer = sides[finer > self.cuts[sides]], finer[finer > self.cuts[sides]]
        first = self.size
        if not len(sides):
            return np.arange(first, first)
        brightness = light.sum(axis=1)[self._lattice_nodes(sides)]
        counts = _lattice_size(self.cuts[sides])
        starts = np.cumsum(counts) - counts
        high, low = np.maximum.reduceat(brightness, starts), np.minimum.reduceat(brightness, starts)
        disagree = high - low > DISAGREE * high
        if disagree.any():
            self._add_lattices(sides[disagree], finer[disagree])
        return np.arange(first, self.size)

    def in_use(self, nodes):
        """Which of ``nodes`` a current lattice holds (a lattice cut again leaves its own out)."""
        used = np.zeros(self.size, bool)
        used[self._lattice_nodes(np.flatnonzero(self.cuts > 0))] = True
        return used[nodes]

    def _lattice_nodes(self, sides):
        """The nodes of ``sides``' current lattices, side after side, row by row."""
        counts = _lattice_size(self.cuts[sides].astype(np.int64))
        within = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        return self.slots[np.repeat(self.first_slot[sides], counts) + within]

    def _add_lattices(self, sides, cuts):
        counts = _lattice_size(cuts)
        owner = np.repeat(np.arange(len(sides)), counts)
        within = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
        n = cuts[owner]
        a = (n + 1.5 - np.sqrt((n + 1.5) ** 2 - 2.0 * within)).astype(np.int64)   # the row of each slot
        a -= (_slot(a, 0, n) > within)
        a += (_slot(a + 1, 0, n) <= within) & (a < n)
        b = within - _slot(a, 0, n)
        side = sides[owner]
        corner = np.select([(a == 0) & (b == 0), a == n, b == n], [0, 1, 2], -1)
        nodes = np.empty(len(owner), np.int64)
        inner = corner < 0
        nodes[inner] = self.size + np.arange(inner.sum())
        self._append(side[inner], np.stack([a[inner] / n[inner], b[inner] / n[inner]], axis=1))
        keys = self.surfaces.corner_points[side[~inner] // 2, corner[~inner]].astype(np.int64) * 2 + side[~inner] % 2
        missing = self.corner_nodes[keys] < 0
        unknown, at = np.unique(keys[missing], return_index=True)
        picked = np.flatnonzero(~inner)[missing][at]
        self.corner_nodes[unknown] = self.size + np.arange(len(unknown))
        self._append(side[picked], np.stack([a[picked] / n[picked], b[picked] / n[picked]], axis=1))
        nodes[~inner] = self.corner_nodes[keys]
        self.cuts[sides] = cuts
        self.first_slot[sides] = len(self.slots) + np.cumsum(counts) - counts
        self.slots = np.concatenate([self.slots, nodes])

    def _append(self, sides, lattice):
        self.faces = np.concatenate([self.faces, sides])
        self.lattice = np.concatenate([self.lattice, lattice.astype(np.float32)])

    def cell(self, faces, weights):
        """The three nodes (n, 3) of each hit's cell (kept ``faces`` (n,), barycentric ``weights``
        (n, 3)) and their weights (n, 3)."""
        sides = _sides(faces)
        n = self.cuts[sides]
        along = weights[:, 1:] * n[:, None].astype(np.float32)
        a = np.clip(np.floor(along[:, 0]).astype(np.int32), 0, n - 1)
        b = np.minimum(np.clip(np.floor(along[:, 1]).astype(np.int32), 0, n - 1), n - 1 - a)
        first, second = along[:, 0] - a.astype(np.float32), along[:, 1] - b.astype(np.float32)
        upper = (first + second > 1.0) & (a + b < n - 1)   # on the last row only lower cells
        slot = self.first_slot[sides] + _slot(a.astype(np.int64), b, n)
        row = n + 1 - a   # from (a, b) to (a + 1, b); (a, b + 1) is the next slot
        # A lower cell's nodes (a, b), (a + 1, b), (a, b + 1); an upper's (a + 1, b + 1), (a, b + 1), (a + 1, b).
        slots = slot[:, None] + np.where(upper[:, None], np.stack([row + 1, np.ones_like(row), row], axis=1),
                                         np.stack([np.zeros_like(row), row, np.ones_like(row)], axis=1))
        shares = np.where(upper[:, None], np.stack([first + second - 1.0, 1.0 - first, 1.0 - second], axis=1),
                          np.stack([1.0 - first - second, first, second], axis=1))
        return self.slots[slots], shares.astype(np.float32)

    def source(self, nodes, frame):
        """``nodes`` as a geometry source (WorldArrays) in ``frame``: a back side's normal is
        turned over; a node starts its rays a step into its triangle."""
        surfaces = self.surfaces
        sides = self.faces[nodes]
        face, back = sides // 2, (sides % 2).astype(bool)
        second, third = self.lattice[nodes].T
        weights = np.stack([1.0 - second - third, second, third], axis=1)
        positions = np.einsum('nc,nci->in', weights, surfaces.corners[face])
        normals = np.einsum('nc,nci->in', weights, surfaces.normals[face])
        normals /= np.maximum(np.sqrt(np.einsum('in,in->n', normals, normals)), 1e-30)
        normals *= np.where(back, -1.0, 1.0).astype(np.float32)
        middle = surfaces.corners[face].mean(axis=1).T
        inward = middle - positions
        inward -= normals * np.einsum('in,in->n', normals, inward)
        inward *= INWARD_STEP / np.maximum(np.sqrt(np.einsum('in,in->n', inward, inward)), 1e-30)
        spacing = surfaces.edge_lengths[face] / np.maximum(self.cuts[sides], 1)
        return WorldArrays(np.ascontiguousarray(positions, np.float32), np.ascontiguousarray(normals, np.float32),
                           frame, spacing.astype(np.float32), starts=(normals + inward).astype(np.float32))


def _sides(faces):
    """Kept faces (n,) as triangle sides: face * 2 + 1 on a back side."""
    back = faces <= -2
    return np.where(back, -faces - 2, faces).astype(np.int64) * 2 + back


CARRIED_BYTES = 36   # a ray's three int32 nodes, three float32 shares and three float32 albedo
CARRIED_MOST = 1 << 29   # bytes of CarriedRays kept; beyond, live relighting makes them again each time


@dataclass
class CarriedRays:
    """A chunk's kept rays as what carries light to its elements: the three nodes (3, S, k)
    int32 of each ray's cell and their shares (3, S, k) float32 (node 0 at no share where it
    missed), and the albedo (3, S, k) float32 at its hit: ``CARRIED_BYTES`` a ray, kept for
    live relighting (in float32: converting float16 cost a moved light more than carrying
    its light)."""
    start: int
    stop: int
    columns: object
    cells: np.ndarray
    shares: np.ndarray
    albedo: np.ndarray

    @classmethod
    def of(cls, rays, nodes):
        sample, element, faces, weights, albedo = rays.hits(nodes.surfaces)
        cell, shares = nodes.cell(faces, weights)
        dense = [np.zeros((3,) + rays.faces.shape, dtype) for dtype in (np.int32, np.float32, np.float32)]
        for array, values in zip(dense, (cell, shares, albedo)):
            array[:, sample, element] = values.T
        return cls(rays.start, rays.stop, rays.columns, *dense)

    @property
    def nbytes(self):
        return self.cells.nbytes + self.shares.nbytes + self.albedo.nbytes

    def carry(self, light, out):
        """Write at this chunk's elements of ``out`` (3, N) the mean over each one's rays of the
        albedo times the ``light`` at the hit (``_channels``), interpolated between its cell's
        nodes."""
        colour, channels = light
        if colour is not None:   # one colour (a light's own term): one look-up serves the three channels
            sums = colour[:, None] * np.einsum('csk,sk->ck', self.albedo, self._interpolated(channels[0]))
        else:
            sums = np.stack([np.einsum('sk,sk->k', self.albedo[channel], self._interpolated(channels[channel]))
                             for channel in range(3)])
        out[:, self.start:self.stop] = (sums / self.cells.shape[1])[:, self.columns]

    def _interpolated(self, values):
        """``values`` (n,) at the nodes, interpolated at each ray's hit (S, k)."""
        return np.einsum('jsk,jsk->sk', self.shares, values[self.cells])


def _channels(light):
    """``light`` (n, 3) as CarriedRays carry it: (colour (3,), [scalar (n,)]) float32 whose
    product it is, or (None, its three channels) where they are not in one proportion (a
    light's own term is, of any sign; a sum, or light once bounced off colours, seldom)."""
    strongest = np.unravel_index(np.argmax(np.abs(light)), light.shape)
    reference = light[strongest]
    if reference == 0.0:
        return np.zeros(3, np.float32), [np.zeros(len(light), np.float32)]
    colour = light[strongest[0]]
    scalar = np.ascontiguousarray(light[:, strongest[1]] / reference, np.float32)
    if not np.allclose(light, scalar[:, None] * colour, rtol=1e-5, atol=1e-6 * abs(reference)):
        return None, [np.ascontiguousarray(light[:, channel], np.float32) for channel in range(3)]
    return colour.astype(np.float32), [scalar]


def bounced(carried, light, size):
    """Per element of a source (``size``), the light (3, N) float32 its rays (CarriedRays, by
    chunk) bring back from ``light`` (n, 3) at the nodes (a missed ray brings none)."""
    out = np.zeros((3, size), np.float32)
    if not len(light):   # no ray hit a caster: no nodes
        return out
    light = _channels(light)
    for chunk in carried:
        chunk.carry(light, out)
    return out


@dataclass
class Gather:
    """What bounced light needs kept: each source's elements' rays (a list of KeptRays per
    source), the nodes they and the nodes' own rays hit, and the rays of the nodes that
    gather (``gathering``: those found before the last bounce, with ``world_colour`` also
    those whose lattice was cut again, their rays forgotten), for ``bounces`` bounces;
    ``direct``: the nodes' own light when they were found (the lattices were cut by it; with
    ``world_colour``, a gathering node's sky from its own rays included).
    Live relighting keeps the rays as CarriedRays, and what each term of the light brought."""
    surfaces: CasterSurfaces
    bounces: int
    elements: list
    sizes: list
    nodes: Nodes
    gathering: np.ndarray
    node_rays: list
    direct: np.ndarray
    carried: list = None
    terms: list = ()
    every_node: WorldArrays = None
    sky: list = None   # per source, its elements' share (1, N) of a uniform world (``gather_steps``)
    own_sky: np.ndarray = None   # (len(gathering),): each gathering node's share of a uniform world, from its rays

    @property
    def nbytes(self):
        rays = sum(kept.nbytes for kept in sum(self.elements, []) + self.node_rays)
        carried = sum(chunk.nbytes for chunk in sum(self.carried or [], []))
        terms = sum(term.nbytes + sum(part.nbytes for part in light) for term, light in self.terms)
        sky = sum(share.nbytes for share in self.sky or ())
        own_sky = 0 if self.own_sky is None else self.own_sky.nbytes
        return rays + carried + terms + sky + own_sky + self.surfaces.nbytes + self.nodes.nbytes + self.direct.nbytes

    def light(self, direct, keep=False):
        """Per source, its elements' bounced light (3, N) float32 from each node's ``direct``
        light (n, 3) (its own bake without bounces).  A node's light is its direct light plus
        what its rays bring back, iterated ``bounces - 1`` times over every gathering node at
        once: a node reached at bounce ``d`` gathers when ``d < bounces``, so each path stops
        at ``bounces``.  ``keep``: keep the rays as CarriedRays for the next call."""
        if keep and self.carried is None and self._fits():
            self.carried = [list(self._carried(number)) for number in range(len(self.elements) + 1)]
            self.elements, self.node_rays = [[] for _ in self.elements], []   # the carried rays say it all
        light = direct
        for _ in range(self.bounces - 1):
            brought = bounced(self._carried(0), light, len(self.gathering))
            light = direct.copy()
            light[self.gathering] += brought.T
        return [bounced(self._carried(number + 1), light, size) for number, size in enumerate(self.sizes)]

    def light_of_terms(self, terms):
        """What ``light`` gives for the sum of ``terms`` (each (n, 3): a light's, the world's...),
        each term's own bounced light kept while it comes again (at its place first): a moved
        light carries only its own.  Where the rays cannot be kept, the sum at once."""
        if self.carried is None and not self._fits():
            return self.light(np.sum(terms, axis=0))
        known = []
        for place, term in enumerate(terms):
            looked = self.terms[place:place + 1] + self.terms[:place] + self.terms[place + 1:]
            known.append(next((pair for pair in looked if np.array_equal(pair[0], term)), None) or
                         (term, self.light(term, keep=True)))
        self.terms = known
        return [np.sum(parts, axis=0) for parts in zip(*(light for _, light in known))]

    def _fits(self):
        """Whether the rays, carried, stay within ``CARRIED_MOST`` bytes."""
        rays = sum(kept.faces.size for kept in sum(self.elements, []) + self.node_rays)
        return rays * CARRIED_BYTES <= CARRIED_MOST

    def node_source(self, frame):
        """Every node as a geometry source in ``frame`` (``Nodes.source``), made once a frame."""
        if self.every_node is None or self.every_node.frame != frame:
            self.every_node = self.nodes.source(np.arange(self.nodes.size), frame)
        return self.every_node

    def _carried(self, number):
        """The node rays' (0) or a source's (1...) CarriedRays, kept or made one by one."""
        if self.carried is not None:
            return self.carried[number]
        return (CarriedRays.of(rays, self.nodes) for rays in ([self.node_rays] + self.elements)[number])


def gather_steps_all(sources, caster, surfaces, bounces, samples, node_samples, direct_steps, world_colour=None):
    """A ``Gather`` of the ``sources``' elements to ``bounces`` bounces, ``samples`` rays each
    (and each element's share of a uniform world from them: ``Gather.sky``),
    as steps yielding ``(done, total)`` elements of each pass in turn: each source's rays,
    then ``node_samples`` of each node each bounce finds (one first found at the last bounce
    casts none).  ``direct_steps(source, world)``: steps giving the light (n, 3) at nodes as a
    source, the world's with ``world``; a bounce's new nodes are lit, their lattices
    ``refine``d by it, and the new ones lit.  ``world_colour`` (3,): a uniform world whose light
    at the nodes that gather comes from their own rays (``Gather.own_sky``), not the world's:
    they then gather before their lattices are refined (by the light with it), and a node whose
    lattice was cut again keeps its rays as missed."""
    elements, shares = [], [np.zeros((1, source.size), np.float32) for source in sources]
    for source, share in zip(sources, shares):
        elements.append((yield from gather_steps(source, caster, surfaces, samples, share)))
    nodes = Nodes(surfaces)
    frame = sources[0].frame
    direct = np.zeros((0, 3), np.float32)
    found = nodes.add(sum(elements, []))
    gathering, node_rays, own_sky = [], [], []

    def gathered(batch):
        """The rays of the nodes ``batch``, numbered among every gathering node, and their sky."""
        offset = sum(len(part) for part in gathering)
        share = np.zeros((1, len(batch)), np.float32)
        kept = (yield from gather_steps(nodes.source(batch, frame), caster, surfaces, node_samples, share)) \
            if len(batch) else []
        for rays in kept:
            rays.start, rays.stop = rays.start + offset, rays.stop + offset
        gathering.append(batch)
        node_rays.extend(kept)
        own_sky.append(share[0])
        return kept, share[0]

    for bounce in range(bounces):
        last = bounce == bounces - 1
        if world_colour is None or last:
            direct = np.concatenate([direct, (yield from _lit(direct_steps, nodes.source(found, frame), True))])
            finer = nodes.refine(direct)
            direct = np.concatenate([direct, (yield from _lit(direct_steps, nodes.source(finer, frame), True))])
            new = np.concatenate([found, finer])
            new = new[nodes.in_use(new)]
            if last or not len(new):
                break
            kept, _ = yield from gathered(new)
        else:   # the nodes gather first, their sky from their rays, then their lattices are cut again
            # (a corner node of a lattice cut again starts its rays at the coarser cell's spacing)
            batches = []
            for batch in (found, None):
                batch = nodes.refine(direct) if batch is None else batch
                light = yield from _lit(direct_steps, nodes.source(batch, frame), False)
                rays, sky = yield from gathered(batch)
                direct = np.concatenate([direct, light + sky[:, None] * np.asarray(world_colour, np.float32)])
                batches.append((batch, rays))
            kept = [rays for batch, rays in batches for rays in _forget(rays, ~nodes.in_use(batch))]
        found = nodes.add(kept)
    return Gather(surfaces, bounces, elements, [source.size for source in sources], nodes,
                  np.concatenate(gathering) if gathering else np.zeros(0, np.int64), node_rays, direct, sky=shares,
                  own_sky=np.concatenate(own_sky) if own_sky else np.zeros(0, np.float32))


def _forget(kept, dropped):
    """The ``kept`` rays (KeptRays of a source), those of its elements ``dropped`` (bool per
    element) marked missed where no other element shares them."""
    first = kept[0].start if kept else 0
    for rays in kept:
        width = rays.faces.shape[1]
        used = np.zeros(width, bool)
        used[np.arange(width)[rays.columns][~dropped[rays.start - first:rays.stop - first]]] = True
        hit = rays.faces != MISSED
        rays.faces[:, ~used] = MISSED
        if rays.albedo is not None:
            rays.albedo = rays.albedo[(rays.faces != MISSED)[hit]]
    return kept


def _lit(direct_steps, source, world):
    """``direct_steps(source, world)``'s light (n, 3) float32, its steps passed on as this pass's."""
    if not source.size:
        return np.zeros((0, 3), np.float32)
    return np.asarray((yield from passed_on(direct_steps(source, world), lambda step: (0, source.size))),
                      np.float32)
