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

from .geometry import INWARD_STEP, WorldArrays
from .rays import _origins, distinct_elements, ray_chunks
from .world import cosine_directions

MISSED = -1   # a kept ray's face where it hit nothing; a back side's is -(face + 2)
MAX_BOUNCES = 8
BOUNCE_SEED = 7   # the gather's rays are not the world's rays (their seed is 0)


@dataclass(frozen=True)
class HitCaster:
    """Rays that say what they hit: ``cast(origins (n, 3), directions (n, 3), lengths (n,))``
    float32 returns (faces (n,) int32, ``MISSED`` where nothing, weights (n, 2) float32 of the
    face's second and third corners at the hit), as ``Occlusion`` does for hits alone."""
    cast: Callable
    reach: float


@dataclass
class CasterSurfaces:
    """Every caster triangle in the bake's frame: its corners (T, 3, 3), their unit shading
    normals (T, 3, 3), its albedo (T, 3) linear, and each corner's spacing (T, 3): the size
    of the triangle, to which a ray started there is precise."""
    corners: np.ndarray
    normals: np.ndarray
    albedo: np.ndarray

    def __post_init__(self):
        edges = self.corners[:, [1, 2]] - self.corners[:, [0, 0]]
        self.face_normals = np.cross(edges[:, 0], edges[:, 1]).astype(np.float32)
        rows = self.corners.reshape(-1, 3).T
        self.point_positions, self.point_normals, columns = distinct_elements(
            np.ascontiguousarray(rows, np.float32), np.ascontiguousarray(self.normals.reshape(-1, 3).T, np.float32))
        self.corner_points = columns.reshape(-1, 3).astype(np.int32)
        points = self.corner_points.reshape(-1)
        count = self.point_positions.shape[1]
        members = np.maximum(np.bincount(points, minlength=count), 1)
        lengths = np.sqrt(np.einsum('tci,tci->tc', edges, edges)).mean(axis=1)
        self.point_spacing = (np.bincount(points, weights=np.repeat(lengths, 3), minlength=count)
                              / members).astype(np.float32)
        self.point_inwards = self._inwards(points, members)

    def _inwards(self, points, members):
        """Per point (3, P), ``INWARD_STEP`` along its surface into its triangles (their unit ways
        from it to their middles, summed), none where those cancel (inside a surface): its rays
        start in front of a surface it meets at an edge (a floor's edge at a wall's foot)."""
        middles = self.corners.mean(axis=1, keepdims=True)
        ways = (middles - self.corners).reshape(-1, 3)
        ways /= np.maximum(np.linalg.norm(ways, axis=1, keepdims=True), np.float32(1e-30))
        summed = np.stack([np.bincount(points, weights=ways[:, axis], minlength=len(members)) for axis in range(3)])
        normals = self.point_normals
        summed -= normals * np.einsum('ij,ij->j', normals, summed)
        length = np.sqrt(np.einsum('ij,ij->j', summed, summed))
        step = np.where(length < 0.25 * members, 0.0, INWARD_STEP / np.maximum(length, 1e-30))
        return (summed * step).astype(np.float32)

    @property
    def size(self):
        return len(self.corners)

    @property
    def nbytes(self):
        return sum(array.nbytes for array in (self.corners, self.normals, self.albedo, self.face_normals,
                                              self.point_positions, self.point_normals, self.corner_points,
                                              self.point_spacing, self.point_inwards))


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

    @property
    def nbytes(self):
        columns = 0 if isinstance(self.columns, slice) else self.columns.nbytes
        return self.faces.nbytes + self.weights.nbytes + columns


def gather_steps(source, caster, surfaces, samples, seed=BOUNCE_SEED):
    """Cast ``samples`` cosine-weighted rays from every element of ``source`` and keep what
    they hit (a ``KeptRays`` per chunk), as steps yielding ``(done, total)`` elements."""
    kept = []
    for start, stop, positions, normals, offsets, _, columns in ray_chunks(source, samples):
        directions, facing = cosine_directions(positions, normals, samples, seed)
        origins = _origins(positions[:, None, :], normals[:, None, :], offsets[:, None, :], directions)
        margins = np.sqrt(np.einsum('ij,ij->j', offsets, offsets))
        lengths = np.broadcast_to(np.maximum(np.float32(caster.reach) - 2.0 * margins, 0.0), directions.shape[1:])
        rays = np.ascontiguousarray(directions.reshape(3, -1).T)
        faces, weights = caster.cast(np.ascontiguousarray(origins.reshape(3, -1).T, np.float32), rays,
                                     np.ascontiguousarray(lengths.reshape(-1), np.float32))
        faces = np.where(np.broadcast_to(facing, directions.shape[1:]).reshape(-1), faces, MISSED)
        kept.append(KeptRays(start, stop, kept_faces(faces.astype(np.int32), rays, surfaces).reshape(directions.shape[1:]),
                             weights.T.astype(np.float16).reshape((2,) + directions.shape[1:]), columns))
        yield stop, source.size
    return kept


class Nodes:
    """The points bounced light is known at: a caster triangle corner's point
    (``CasterSurfaces.points``) on one side, numbered as rays find them."""

    def __init__(self, surfaces):
        self.surfaces = surfaces
        self.index = np.full(2 * surfaces.point_positions.shape[1], -1, np.int64)   # point * 2 + back -> node
        self.keys = np.zeros(0, np.int64)

    @property
    def size(self):
        return len(self.keys)

    def corner_keys(self, faces):
        """Each kept face's (n,) three corners' keys (n, 3): point * 2 + 1 on a back side."""
        back = faces <= -2
        face = np.where(back, -faces - 2, faces)
        return self.surfaces.corner_points[face].astype(np.int64) * 2 + back[:, None]

    def add(self, kept):
        """Number the corners the ``kept`` rays (KeptRays) hit that have no node yet; returns
        the new nodes' indices."""
        found = [self.corner_keys(rays.faces[rays.faces != MISSED]).reshape(-1) for rays in kept]
        keys = np.unique(np.concatenate(found)) if found else np.zeros(0, np.int64)
        keys = keys[self.index[keys] < 0]
        first = self.size
        self.index[keys] = np.arange(first, first + len(keys))
        self.keys = np.concatenate([self.keys, keys])
        return np.arange(first, self.size)

    def source(self, nodes, frame):
        """``nodes`` as a geometry source (WorldArrays) in ``frame``: a back side's normal is
        turned over, its step into its triangles kept."""
        keys = self.keys[nodes]
        points, back = keys // 2, (keys % 2).astype(bool)
        surfaces = self.surfaces
        normals = surfaces.point_normals[:, points] * np.where(back, -1.0, 1.0).astype(np.float32)
        return WorldArrays(surfaces.point_positions[:, points], normals, frame, surfaces.point_spacing[points],
                           starts=normals + surfaces.point_inwards[:, points])


def bounced(kept, nodes, light, size):
    """Per element of a source (``size``), the light its ``kept`` rays bring back (3, N)
    float32: the mean over its rays of the hit face's albedo times ``light`` (n, 3) at the
    hit, interpolated between the face's corners' nodes (a missed ray brings none)."""
    out = np.zeros((3, size), np.float32)
    for rays in kept:
        count, distinct = rays.faces.shape
        sample, element = np.nonzero(rays.faces != MISSED)
        faces = rays.faces[sample, element]
        corners = nodes.index[nodes.corner_keys(faces)]
        second, third = (rays.weights[axis, sample, element].astype(np.float32) for axis in range(2))
        weights = np.stack([1.0 - second - third, second, third], axis=1)
        albedo = nodes.surfaces.albedo[np.where(faces <= -2, -faces - 2, faces)]
        brought = albedo * np.einsum('nc,nci->ni', weights, light[corners])
        sums = np.stack([np.bincount(element, weights=brought[:, channel], minlength=distinct)
                         for channel in range(3)])
        out[:, rays.start:rays.stop] = (sums / count)[:, rays.columns]
    return out


@dataclass
class Gather:
    """What bounced light needs kept: each source's elements' rays (a list of KeptRays per
    source), the nodes they and the nodes' own rays hit, and the rays of the nodes that
    gather (``gathering``: those found before the last bounce), for ``bounces`` bounces."""
    surfaces: CasterSurfaces
    bounces: int
    elements: list
    sizes: list
    nodes: Nodes
    gathering: np.ndarray
    node_rays: list

    @property
    def nbytes(self):
        rays = sum(kept.nbytes for kept in sum(self.elements, []) + self.node_rays)
        return rays + self.surfaces.nbytes + self.nodes.index.nbytes + self.nodes.keys.nbytes

    def light(self, direct):
        """Per source, its elements' bounced light (3, N) float32 from each node's ``direct``
        light (n, 3) (its own bake without bounces).  A node's light is its direct light plus
        what its rays bring back, iterated ``bounces - 1`` times over every gathering node at
        once: a node reached at bounce ``d`` gathers when ``d < bounces``, so each path stops
        at ``bounces``."""
        light = direct
        for _ in range(self.bounces - 1):
            brought = bounced(self.node_rays, self.nodes, light, len(self.gathering))
            light = direct.copy()
            light[self.gathering] += brought.T
        return [bounced(kept, self.nodes, light, size) for kept, size in zip(self.elements, self.sizes)]


def gather_steps_all(sources, caster, surfaces, bounces, samples):
    """A ``Gather`` of the ``sources``' elements to ``bounces`` bounces, as steps yielding
    ``(done, total)`` elements of each pass in turn: each source's rays, then the rays of the
    nodes each bounce finds (a node first found at the last bounce casts none)."""
    elements = []
    for source in sources:
        elements.append((yield from gather_steps(source, caster, surfaces, samples)))
    nodes = Nodes(surfaces)
    new = nodes.add(sum(elements, []))
    gathering, node_rays = [], []
    for _ in range(bounces - 1):
        if not len(new):
            break
        offset = sum(len(found) for found in gathering)
        kept = yield from gather_steps(nodes.source(new, sources[0].frame), caster, surfaces, samples)
        for rays in kept:   # the nodes' rays, numbered among every gathering node
            rays.start, rays.stop = rays.start + offset, rays.stop + offset
        gathering.append(new)
        node_rays += kept
        new = nodes.add(kept)
    return Gather(surfaces, bounces, elements, [source.size for source in sources], nodes,
                  np.concatenate(gathering) if gathering else np.zeros(0, np.int64), node_rays)
