# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry sources for the shading driver: arrays of points and normals, chunk by chunk, in
the bake's ``Frame``; and where their rays start.  See docs/design.md."""

from dataclasses import dataclass
import math

import numpy as np

from .vectors import row_hashes

# Beyond this magnitude float32 products overflow: scene data past it is refused.
MAX_MAGNITUDE = 1e30
# What Blender stores when the limit itself is typed: float32(1e30) is a little above 1e30.
MAGNITUDE_LIMIT = float(np.float32(MAX_MAGNITUDE))


@dataclass(frozen=True)
class Frame:
    """The space the kernels compute in: world space moved by ``-origin`` and scaled by
    ``2 ** -exponent``, around baked meshes whose bounding box is centred on ``centre``.

    Scaled so that the meshes span about 1, a squared distance neither overflows nor
    underflows float32, whatever the scene's size (objects of 1e30 or 1e-30); a power of two
    scales exactly, and the light model puts the scale back into its ``1 / d^2``.  Meshes far
    from the world's origin for their size (coordinates of 1e30 +- 1) are also moved to it,
    so that float32 resolves them; otherwise the origin stays, and the frame is exactly as
    precise as float32 world space.
    """
    origin: tuple = (0.0, 0.0, 0.0)
    exponent: int = 0
    centre: tuple = (0.0, 0.0, 0.0)

    # How far from the origin, in sizes of the meshes, they are moved to it.
    RECENTRE = 4096.0

    @classmethod
    def around(cls, low, high):
        """The frame of meshes whose world-space bounding box is [low, high]."""
        low, high = np.asarray(low, np.float64), np.asarray(high, np.float64)
        extent = float(np.max(high - low))
        centre = (low + high) / 2.0
        exponent = math.frexp(extent)[1] if extent > 0.0 else 0
        moved = float(np.max(np.abs(centre))) > cls.RECENTRE * extent
        return cls(tuple(centre) if moved else (0.0, 0.0, 0.0), exponent, tuple(centre))

    @property
    def scale(self):
        return math.ldexp(1.0, -self.exponent)

    def point(self, position):
        """A world-space point in the frame, float64."""
        return (np.asarray(position, np.float64) - np.asarray(self.origin)) * self.scale

    def from_centre(self, position):
        """A world-space point relative to the meshes' centre, in frame units, float64."""
        return (np.asarray(position, np.float64) - np.asarray(self.centre)) * self.scale

    def transform(self, matrix):
        """An object matrix's (linear, translation (3, 1), normal linear) in the frame, float32.

        The normal matrix is scaled to a largest entry of 1 (normals are made unit length
        afterwards), so that an object scaled by 1e30 or 1e-30 keeps its normals.
        """
        matrix = np.asarray(matrix, np.float64)
        normals = normal_matrix(matrix)
        largest = np.max(np.abs(normals))
        if largest > 0.0:
            normals = normals / largest
        return ((matrix[:3, :3] * self.scale).astype(np.float32),
                self.point(matrix[:3, 3]).astype(np.float32).reshape(3, 1), normals.astype(np.float32))


IDENTITY = Frame()
_BOX_CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], bool)


def normal_matrix(matrix):
    """The inverse transpose of the 3 x 3 part, up to a positive factor.

    It is the cofactor matrix times the sign of the determinant, which stays defined
    when the object is flattened to a plane (determinant 0) and keeps a mirrored
    object's normals pointing outwards.
    """
    linear = np.asarray(matrix, dtype=np.float64)[:3, :3]
    x, y, z = linear.T.tolist()
    # Scalar crosses: np.cross costs tens of microseconds a call, per object.
    columns = (_cross(y, z), _cross(z, x), _cross(x, y))
    sign = -1.0 if sum(a * b for a, b in zip(x, columns[0])) < 0.0 else 1.0
    return np.array(columns).T * sign


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _transform_rows(linear, rows, out):
    """``out`` (3, k) = ``linear`` (3, 3) times the (k, 3) ``rows`` transposed.

    A product with the transposed rows de-interleaves them for free.  BLAS takes
    another code path for a single row, with other roundings; padding it to two rows
    keeps every element's result independent of how the elements were chunked.
    """
    if len(rows) == 1:
        padded = np.zeros((2, 3), rows.dtype)
        padded[0] = rows[0]
        out[:] = np.matmul(linear, padded.T)[:, :1]
    else:
        np.matmul(linear, rows.T, out=out)


def normalize_columns(normals, scratch):
    """Make each column of (3, k) ``normals`` unit length in place; a zero column stays zero."""
    length = np.einsum('ij,ij->j', normals, normals, out=scratch)
    np.sqrt(length, out=length)
    # Adding the smallest normal float changes no length but 0, and keeps zero normals at zero.
    np.add(length, np.finfo(normals.dtype).tiny, out=length)
    np.divide(normals, length, out=normals)


class MeshPiece:
    """One mesh as read from Blender: object-space (V, 3) positions and (E, 3) normals,
    one per element (vertex or face corner), and its object matrix.

    ``element_vertices`` maps each element to its vertex (face corners); None when the
    elements are the vertices.  ``faces`` (E, 3): the normal of each element's face where it
    leans from the element's (a smooth face corner), light from below it reaching nothing,
    as in Cycles; None: the normals.  ``groups``: a vertex bake's ``CornerGroups`` when its
    elements are groups of its vertices' face corners (``corner_groups``), else None.
    ``start_directions`` (E, 3) and ``spacing`` (V,) or None: the unit directions its
    elements' rays start off along (``ray_start_directions``) and its vertices' spacing
    (``vertex_spacing``), set once rays are to be cast from it.  ``output_size``: the
    elements a bake writes (its vertices, for groups).
    """

    def __init__(self, positions, normals, matrix, element_vertices=None, faces=None, groups=None):
        self.positions = np.ascontiguousarray(positions, np.float32)
        self.normals = np.ascontiguousarray(normals, np.float32)
        self.element_vertices = element_vertices
        self.faces = None if faces is None else np.ascontiguousarray(faces, np.float32)
        self.groups = groups
        self.start_directions = None
        self.spacing = None
        self.size = len(self.normals)
        self.output_size = len(self.positions) if groups is not None else self.size
        # The bounding box's corners, float64: the frame is made from them.
        self._corners = (np.where(_BOX_CORNERS, self.positions.max(axis=0), self.positions.min(axis=0))
                         .astype(np.float64) if len(self.positions) else None)
        self.set_matrix(matrix)

    def set_matrix(self, matrix):
        self.matrix = np.array(matrix, dtype=np.float64)
        self._framed = self._bounds = None

    def outputs(self, rows):
        """The values a bake writes from its elements' ``rows``: for corner groups, each
        vertex's (``vertex_means``)."""
        if self.groups is None:
            return rows
        return vertex_means(rows, self.element_vertices, self.groups.shares, self.output_size)

    def world_bounds(self):
        """(low, high) of the positions' bounding box moved to world space, float64."""
        if self._bounds is None:
            corners = self._corners @ self.matrix[:3, :3].T + self.matrix[:3, 3]
            self._bounds = corners.min(axis=0), corners.max(axis=0)
        return self._bounds

    def transform(self, frame):
        """The piece's (linear, translation, normal linear) in ``frame``, kept until the
        matrix or the frame changes."""
        return self._in_frame(frame)[0]

    def stretch(self, frame):
        """How much the piece's matrix in ``frame`` lengthens a line at most (its largest column)."""
        return self._in_frame(frame)[1]

    def _in_frame(self, frame):
        if self._framed is None or self._framed[0] != frame:
            transform = frame.transform(self.matrix)
            self._framed = (frame, (transform, np.float32(np.linalg.norm(transform[0], axis=0).max())))
        return self._framed[1]

    def fill(self, start, stop, positions_out, normals_out, gathered, frame):
        """Positions and (not yet unit) normals of elements [start, stop) in ``frame``."""
        linear, translation, normal_linear = self.transform(frame)
        if self.element_vertices is None:
            rows = self.positions[start:stop]
        else:
            rows = np.take(self.positions, self.element_vertices[start:stop], axis=0,
                           out=gathered[:stop - start])
        _transform_rows(linear, rows, positions_out)
        np.add(positions_out, translation, out=positions_out)
        _transform_rows(normal_linear, self.normals[start:stop], normals_out)

    def fill_faces(self, start, stop, out, frame):
        """Elements [start, stop)'s face normals (not yet unit) in ``frame``, (3, k)."""
        _transform_rows(self.transform(frame)[2], (self.normals if self.faces is None else self.faces)[start:stop], out)

    def fill_start_directions(self, start, stop, directions_out, scratch, frame):
        """The unit directions (3, k) rays start off elements [start, stop) along, in ``frame``
        (``ray_start_directions``; the normals until those are found).  Moved as normals are:
        under a non-uniform scale the step along the surface turns a little, but a quarter
        of a lift cannot bring the start back onto the surface."""
        directions = self.normals if self.start_directions is None else self.start_directions
        _transform_rows(self.transform(frame)[2], directions[start:stop], directions_out)
        normalize_columns(directions_out, scratch)

    def fill_spacing(self, start, stop, out, frame):
        """Elements [start, stop)'s vertices' spacing (``vertex_spacing``) in ``frame``, (k,),
        by the object's largest stretch; 0 until it is found."""
        if self.spacing is None:
            out[:] = 0.0
            return
        rows = self.spacing if self.element_vertices is None else self.spacing[self.element_vertices]
        np.multiply(rows[start:stop], self.stretch(frame), out=out)


AGREEING = 1.0 - 1e-6   # the cosine above which two unit normals are one (float32's noise)
# The cosine above which a smooth corner's face counts as its normal: below a face 5 degrees
# from it lies 0.19 % of an open sky, some of it lit in Cycles too (docs/accuracy.md); a fine
# smooth mesh's vertices then stay its vertex bake's elements.
FACE_AGREEING = math.cos(math.radians(5.0))


@dataclass
class CornerGroups:
    """A vertex bake's elements where a mesh's face corners differ at a vertex (flat faces,
    sharp edges, custom normals, or a smooth corner's face leaning from its normal): Cycles
    bakes each corner and gives a vertex their mean, so each element is one vertex's corners
    of one normal and face, ``shares`` (E,) float64 their part of the vertex's corners.
    ``corner_vertices`` (C,), ``corner_normals`` (C, 3) and ``first_corners`` (E,; -1 for a
    loose vertex) find the rays' start directions as a corner bake's, then are dropped."""
    shares: np.ndarray
    corner_vertices: np.ndarray = None
    corner_normals: np.ndarray = None
    first_corners: np.ndarray = None


def corner_groups(vertex_normals, corner_vertices, corner_normals, faces, chunk=1 << 20):
    """A vertex bake's elements from its (C,) face corners' vertices, normals and faces (C, 3;
    a corner's normal where its face agrees): (element vertices (E,), normals (E, 3), faces
    (E, 3; None where none leans), CornerGroups), sorted by vertex; None where every corner has its vertex's normal
    and face, the vertices then being the elements.  A vertex without corners (loose) is an
    element of its own."""
    if not len(corner_vertices) or _all_agree(vertex_normals, corner_vertices, corner_normals, faces, chunk):
        return None
    keys = np.empty(len(corner_vertices), np.uint64)
    for rows in range(0, len(keys), chunk):
        keys[rows:rows + chunk] = row_hashes(np.concatenate(
            [corner_vertices[rows:rows + chunk, None].view(np.float32), corner_normals[rows:rows + chunk],
             faces[rows:rows + chunk]], axis=1))
    _, first, members = np.unique(keys, return_index=True, return_counts=True)
    loose = np.flatnonzero(np.bincount(corner_vertices, minlength=len(vertex_normals)) == 0)
    first = np.concatenate([first, np.full(len(loose), -1)])
    vertices = np.concatenate([corner_vertices[first[:len(first) - len(loose)]], loose]).astype(np.int32)
    members = np.concatenate([members, np.ones(len(loose), np.int64)])
    order = np.lexsort((first, vertices))   # a vertex's groups together: they share its rays
    first, vertices, members = first[order], vertices[order], members[order]
    shares = members / np.bincount(vertices, weights=members, minlength=len(vertex_normals))[vertices]
    normals = np.where((first < 0)[:, None], vertex_normals[vertices], corner_normals[first])
    group_faces = np.where((first < 0)[:, None], normals, faces[first])
    return (vertices, normals, None if np.array_equal(group_faces, normals) else group_faces,
            CornerGroups(shares, corner_vertices, corner_normals, first))


def _all_agree(vertex_normals, corner_vertices, corner_normals, faces, chunk):
    """Whether every corner's normal and face are its vertex's normal (to float32's noise)."""
    for rows in range(0, len(corner_vertices), chunk):
        own = vertex_normals[corner_vertices[rows:rows + chunk]]
        if not ((np.einsum('ij,ij->i', own, corner_normals[rows:rows + chunk]) > AGREEING).all()
                and (np.einsum('ij,ij->i', own, faces[rows:rows + chunk]) > AGREEING).all()):
            return False
    return True


def leaning_faces(corner_normals, faces, sizes):
    """Each face corner's face normal (C, 3) from the faces' normals (F, 3, from their positions:
    Blender 5.3's ``Mesh.polygon_normals`` holds others on a mesh with custom normals) and sizes
    (F,), the corner's own normal where the two agree within ``FACE_AGREEING``, or None where all
    do (a flat-shaded or finely divided mesh): Cycles takes no light from below a face
    (docs/accuracy.md), which only changes a smooth corner's light."""
    if not len(faces):
        return None
    leaning = np.repeat(faces, sizes, axis=0)
    agree = (np.einsum('ij,ij->i', leaning, corner_normals) > FACE_AGREEING) | ~leaning.any(axis=1)   # or no area
    if agree.all():
        return None
    leaning[agree] = corner_normals[agree]
    return leaning


def corners_are_vertices(vertex_normals, corner_vertices, faces, sizes, chunk=1 << 20):
    """Whether every face (normals (F, 3), sizes (F,); corners' vertices (C,)) is within
    ``FACE_AGREEING`` of its vertices' normals: on a mesh whose smooth corners have their
    vertex's normal (no custom normals or sharp edges), each vertex's corners then light as the
    vertex (a fine mesh, flat or smooth: a big grid or a scan keeps its vertices as elements)."""
    ends = np.cumsum(sizes, dtype=np.int64)
    for first in range(0, len(faces), chunk):   # bounded temporaries
        last = min(first + chunk, len(faces))
        face = np.repeat(faces[first:last], sizes[first:last], axis=0)
        corners = corner_vertices[int(ends[first] - sizes[first]):int(ends[last - 1])]
        if not ((np.einsum('ij,ij->i', face, vertex_normals[corners]) > FACE_AGREEING) | ~face.any(axis=1)).all():
            return False   # (a face of no area agrees)
    return True


def vertex_means(rows, element_vertices, shares, vertex_count):
    """Each vertex's value (V,) or (V, k) from its groups' ``rows`` (E,) or (E, k) and
    ``shares`` (``CornerGroups``): the mean of its corners', float64 sums back in ``rows``' type."""
    flat = rows.reshape(len(rows), -1)
    out = np.empty((vertex_count, flat.shape[1]), rows.dtype)
    for column in range(flat.shape[1]):
        out[:, column] = np.bincount(element_vertices, weights=flat[:, column] * shares, minlength=vertex_count)
    return out.reshape((vertex_count,) + rows.shape[1:])


# How far rays start from their element: enough float32 steps of its coordinates, and a
# share of the faces around it (the size of the numbers its ray meets first); its own, never
# the scene's, so that a far object or a vast ground takes no contact shadow away.
FLOAT_STEPS = 16.0
SPACING_SHARE = 1e-4


def ray_offsets(positions, spacing):
    """How far rays start from elements at ``positions`` (3, k), whose faces around are
    ``spacing`` (k,) long, in the same units, (k,) float32."""
    magnitude = np.abs(positions).max(axis=0) if positions.shape[1] else np.zeros(0, positions.dtype)
    return np.maximum(np.float32(FLOAT_STEPS * np.finfo(np.float32).eps) * magnitude,
                      np.float32(SPACING_SHARE) * spacing).astype(np.float32)


LEANING = 0.25       # the least cosine between a vertex's normal and a face corner's that it lifts by
# The step into the faces around, in lifts: any step clears a surface the element lies on;
# a short one keeps clear of a face across a narrow groove, which a smooth normal's
# "along the surface" leans into (a vase's lip: 0 against Cycles' 0.27 with a whole step).
INWARD_STEP = 0.25


def ray_start_directions(positions, normals, topology, corners, chunk=1 << 20):
    """The directions rays start off a mesh's elements along, (E, 3) float32 in object space, for unit
    ``normals`` (E, 3) of its vertices (``topology``: its edges' vertices (L, 2)) or of its
    face corners (``corners``; ``topology``: the corners' vertices and the faces' sizes): a
    unit lift off the surface, and ``INWARD_STEP`` of that along it into the faces around
    (``vertex_inwards``, ``corner_inwards``; none inside a surface).  A face corner's lift
    is its vertex's normal where that leans to the corner's (at a crease, the lift off both
    faces: out of a narrow groove, and off the wall a floor's corner lies on when they share
    the vertex), else its own normal; a vertex's is its normal."""
    if corners:
        corner_vertices, face_sizes = topology
        directions = corner_inwards(positions, corner_vertices, face_sizes, normals, chunk)
    else:
        directions = vertex_inwards(positions, topology, chunk)
    vertex_normals = None if not corners else _unit_rows(np.stack(
        [np.bincount(corner_vertices, weights=normals[:, axis], minlength=len(positions)) for axis in range(3)],
        axis=1).astype(np.float32))
    for rows in range(0, len(directions), chunk):   # bounded temporaries
        part, normal = directions[rows:rows + chunk], normals[rows:rows + chunk]
        part -= normal * np.einsum('ij,ij->i', normal, part)[:, None]     # along the surface
        length = np.sqrt(np.einsum('ij,ij->i', part, part))
        part *= np.where(length < 0.25, 0.0, INWARD_STEP / np.maximum(length, 0.25))[:, None]   # mostly off it: none
        lift = normal
        if vertex_normals is not None:
            vertex = vertex_normals[corner_vertices[rows:rows + chunk]]
            lift = np.where((np.einsum('ij,ij->i', vertex, normal) > LEANING)[:, None], vertex, normal)
        part += lift
    return directions


def start_direction_steps(pieces, topologies, batch=1 << 20):
    """Find the start directions of ``pieces`` (MeshPieces, ``ray_start_directions``) from their
    ``topologies`` (each piece's edges, or its faces' sizes for face corners and corner groups),
    several small pieces of one kind at once (per call, numpy's fixed cost is most of a small
    mesh's), about ``batch`` elements at a time.  A generator yielding ``(done, total)``
    elements before each part of the work (a batch's directions, then its vertices' spacing):
    a long bake's steps."""
    total = sum(piece.size for piece in pieces)
    done = 0
    for by_corners in (False, True):
        kind = [(piece, topology) for piece, topology in zip(pieces, topologies)
                if (piece.element_vertices is not None) == by_corners]
        start = 0
        while start < len(kind):
            stop, size = start, 0
            while stop < len(kind) and (stop == start or size + kind[stop][0].size <= batch):
                size += kind[stop][0].size
                stop += 1
            yield from _start_directions_together(*zip(*kind[start:stop]), by_corners, done, total)
            start, done = stop, done + size


def _direction_inputs(piece):
    """(normals, their vertices or None) a piece's start directions are found from: for
    corner groups, their corners'."""
    if piece.groups is not None:
        return piece.groups.corner_normals, piece.groups.corner_vertices
    return piece.normals, piece.element_vertices


def _start_directions_together(pieces, topologies, corners, done, total):
    yield done, total
    inputs = [_direction_inputs(piece) for piece in pieces]
    vertex_starts = np.cumsum([0] + [len(piece.positions) for piece in pieces])
    if len(pieces) == 1:   # a big mesh alone: no copies
        positions, (normals, element_vertices) = pieces[0].positions, inputs[0]
        topology = (element_vertices, topologies[0]) if corners else topologies[0]
    else:
        positions = np.concatenate([piece.positions for piece in pieces])
        normals = np.concatenate([rows for rows, _ in inputs])
        if corners:
            topology = (np.concatenate([vertices + first for (_, vertices), first in zip(inputs, vertex_starts)]),
                        np.concatenate(topologies))
        else:
            topology = np.concatenate([edges + first for edges, first in zip(topologies, vertex_starts)])
    directions = ray_start_directions(positions, normals, topology, corners)
    element_starts = np.cumsum([0] + [len(rows) for rows, _ in inputs])
    for piece, first, last in zip(pieces, element_starts, element_starts[1:]):
        piece.start_directions = _own_directions(piece, directions[first:last])
    yield done, total
    spacing = vertex_spacing(positions, topology, corners)
    for piece, first, last in zip(pieces, vertex_starts, vertex_starts[1:]):
        piece.spacing = spacing[first:last]


def _own_directions(piece, directions):
    """A piece's start directions from those found for ``_direction_inputs``: each corner
    group's first corner's (a loose vertex's normal); the groups' corners are dropped."""
    groups = piece.groups
    if groups is None:
        return directions
    own = np.where((groups.first_corners < 0)[:, None], piece.normals, directions[groups.first_corners])
    piece.groups = CornerGroups(groups.shares)
    return own


def vertex_spacing(positions, topology, corners, chunk=1 << 20):
    """Per vertex (V,) float32, the mean length of its edges (``topology`` as for
    ``ray_start_directions``: the edges, or the face corners' vertices and the faces' sizes, whose
    consecutive corners make the edges), 0 for a loose vertex: the size of the triangles
    around it, to which a ray started there is precise."""
    lengths = np.zeros(len(positions), np.float64)
    members = np.zeros(len(positions), np.int64)
    if corners:
        corner_vertices, face_sizes = topology
        parts = (np.stack([corner_vertices[start:stop], corner_vertices[start:stop][_following(sizes)]], axis=1)
                 for start, stop, sizes in _face_chunks(face_sizes, chunk))
    else:
        parts = (topology[rows:rows + chunk] for rows in range(0, len(topology), chunk))
    for edges in parts:
        along = positions[edges[:, 1]] - positions[edges[:, 0]]
        length = np.sqrt(np.einsum('ij,ij->i', along, along))
        for column in range(2):
            lengths += np.bincount(edges[:, column], weights=length, minlength=len(positions))
            members += np.bincount(edges[:, column], minlength=len(positions))
    return (lengths / np.maximum(members, 1)).astype(np.float32)


def _face_chunks(face_sizes, chunk):
    """(first corner, last corner + 1, those faces' sizes) of consecutive whole faces, about
    ``chunk`` corners at a time."""
    ends = np.cumsum(face_sizes, dtype=np.int64)
    first_face = 0
    while first_face < len(face_sizes):
        start = int(ends[first_face] - face_sizes[first_face])
        last_face = max(first_face + 1, int(np.searchsorted(ends, start + chunk, side='right')))
        yield start, int(ends[last_face - 1]), face_sizes[first_face:last_face]
        first_face = last_face


def _following(face_sizes):
    """Each corner's next one in its face (consecutive faces of ``face_sizes``), (k,)."""
    ends = np.cumsum(face_sizes)
    following = np.arange(1, int(ends[-1]) + 1) if len(ends) else np.zeros(0, np.int64)
    following[ends - 1] = ends - face_sizes   # each face's last corner is followed by its first
    return following


def _unit_rows(rows):
    """Rows (n, 3) of unit length; a zero row stays zero."""
    return rows / np.maximum(np.sqrt(np.einsum('ij,ij->i', rows, rows)), np.finfo(rows.dtype).tiny)[:, None]


def vertex_inwards(positions, edges, chunk=1 << 20):
    """Per vertex (V, 3) float32, the sum of the unit edges (L, 2) from it to its
    neighbours: its way into the surface around it; zero where they cancel (inside a
    surface: less than a quarter of their number).  A vertex on a surface's border or
    crease, where it may meet another surface (a floor at a wall's foot, welded or not),
    gets the way into its own surface: rays that start a step along it start in front of the
    other surface, not on it nor behind it.  ``chunk`` edges at a time."""
    inwards = np.zeros(positions.shape, np.float32)
    members = np.zeros(len(positions), np.int32)
    for rows in range(0, len(edges), chunk):
        first, second = edges[rows:rows + chunk, 0], edges[rows:rows + chunk, 1]
        along = _unit_rows(positions[second] - positions[first])
        _add_rows(inwards, members, np.concatenate([first, second]), np.concatenate([along, -along]))
    _cancelled(inwards, members, chunk)
    return inwards


def corner_inwards(positions, corner_vertices, face_sizes, corner_normals, chunk=1 << 20):
    """Per face corner (E, 3) float32, the way into the faces around it: the sum of the unit
    ways from its vertex towards the middle of its two neighbours, over the corners of its
    vertex with its normal (its flat neighbourhood: they share its rays; by their bits);
    zero where they cancel (``vertex_inwards``).  ``chunk`` corners at a time."""
    keys = np.empty(len(corner_vertices), np.uint64)
    for rows in range(0, len(keys), chunk):
        keys[rows:rows + chunk] = row_hashes(np.concatenate(
            [corner_vertices[rows:rows + chunk, None].view(np.float32), corner_normals[rows:rows + chunk]], axis=1))
    _, groups = np.unique(keys, return_inverse=True)
    groups = groups.reshape(-1)
    count = int(groups.max()) + 1 if len(groups) else 0
    inwards = np.zeros((count, 3), np.float32)
    members = np.zeros(count, np.int32)
    for start, stop, sizes in _face_chunks(face_sizes, chunk):
        _add_rows(inwards, members, groups[start:stop], _toward_neighbours(positions, corner_vertices[start:stop], sizes))
    _cancelled(inwards, members, chunk)
    return inwards[groups]


def _cancelled(inwards, members, chunk):
    """Zero the sums (n, 3) under a quarter of their ``members``' number: ways that cancel."""
    for rows in range(0, len(inwards), chunk):   # bounded temporaries
        part = inwards[rows:rows + chunk]
        part[np.einsum('ij,ij->i', part, part) < (0.25 * members[rows:rows + chunk]) ** 2] = 0.0


def _add_rows(sums, members, groups, rows):
    """Add ``rows`` (k, 3) to ``sums`` at ``groups`` (k,), and their number to ``members``."""
    low, high = int(groups.min()), int(groups.max()) + 1
    local = groups - low
    for axis in range(3):
        sums[low:high, axis] += np.bincount(local, weights=rows[:, axis], minlength=high - low)
    members[low:high] += np.bincount(local, minlength=high - low).astype(np.int32)


def _toward_neighbours(positions, corner_vertices, face_sizes):
    """The unit ways (k, 3) from consecutive faces' corners towards the middle of their two
    neighbours in their face."""
    following = _following(face_sizes)
    preceding = np.empty_like(following)
    preceding[following] = np.arange(len(following))
    corners = positions[corner_vertices]
    return _unit_rows(corners[following] + corners[preceding] - 2.0 * corners)


class MeshPieces:
    """Consecutive mesh pieces seen as one array of elements, moved into the frame of their
    world bounds and normalized a chunk at a time."""

    def __init__(self, pieces, frame=None):
        self.pieces = list(pieces)
        self.offsets = np.concatenate(([0], np.cumsum([piece.size for piece in self.pieces]))).astype(np.int64)
        self.size = int(self.offsets[-1])
        # What a bake writes: the elements, or for corner groups their vertices.
        self.output_offsets = np.concatenate(([0], np.cumsum([piece.output_size for piece in self.pieces])))
        self.output_size = int(self.output_offsets[-1])
        self.grouped = any(piece.groups is not None for piece in self.pieces)
        self.frame = frame or pieces_frame(self.pieces)
        # Face corners: several elements at one position, often with one normal.
        self.may_repeat = any(piece.element_vertices is not None for piece in self.pieces)
        self.leaning = any(piece.faces is not None for piece in self.pieces)

    def fill(self, start, stop, buffers):
        """(positions, normals) of elements [start, stop), (3, k) float32, in ``buffers``."""
        count = stop - start
        positions, normals = buffers.p[:, :count], buffers.n[:, :count]
        for piece, low, high, columns in self._spans(start, stop):
            piece.fill(low, high, positions[:, columns], normals[:, columns], buffers.rows, self.frame)
        normalize_columns(normals, buffers.scratch[:count])
        return positions, normals

    def outputs(self, rows, out=None):
        """The values a bake writes (output_size rows, into ``out`` when given) from the
        elements' ``rows`` (``MeshPiece.outputs``): ``rows`` themselves when no piece has
        corner groups and no ``out`` is given."""
        if not self.grouped and out is None:
            return rows
        out = np.empty((self.output_size,) + rows.shape[1:], rows.dtype) if out is None else out
        for piece, start, stop, first, last in zip(self.pieces, self.offsets, self.offsets[1:], self.output_offsets,
                                                   self.output_offsets[1:]):
            out[first:last] = piece.outputs(rows[start:stop])
        return out

    def faces(self, start, stop, buffers):
        """Unit face normals (3, k) of elements [start, stop) in ``buffers`` (``MeshPiece``'s
        ``faces``), or None when no element leans from its face."""
        if not self.leaning:
            return None
        faces = buffers.f[:, :stop - start]
        for piece, low, high, columns in self._spans(start, stop):
            piece.fill_faces(low, high, faces[:, columns], self.frame)
        normalize_columns(faces, buffers.scratch[:stop - start])
        return faces

    def start_offsets(self, start, stop, buffers, positions):
        """The ray start offsets of elements [start, stop): where their rays start, relative to
        them (``ray_offsets`` along ``MeshPiece.fill_start_directions``), (3, k) in ``buffers``."""
        count = stop - start
        directions, spacing = buffers.directions[:, :count], buffers.spacing[:count]
        for piece, low, high, columns in self._spans(start, stop):
            piece.fill_start_directions(low, high, directions[:, columns], buffers.scratch[columns], self.frame)
            piece.fill_spacing(low, high, spacing[columns], self.frame)
        directions *= ray_offsets(positions, spacing)
        return directions

    def _spans(self, start, stop):
        """(piece, its first and last element, their columns in the chunk) of the pieces
        that elements [start, stop) cover."""
        first = int(np.searchsorted(self.offsets, start, side='right')) - 1
        for index in range(first, len(self.pieces)):
            piece_start = self.offsets[index]
            if piece_start >= stop:
                break
            low, high = max(start, piece_start), min(stop, self.offsets[index + 1])
            if high > low:
                yield self.pieces[index], low - piece_start, high - piece_start, slice(low - start, high - start)

    def frame_bounds(self):
        """(low, high) of the pieces' bounding box in the frame, float64."""
        low, high = pieces_bounds(self.pieces)
        return self.frame.point(low), self.frame.point(high)

    def element_piece(self, element):
        """The index of the piece that holds ``element``."""
        return int(np.searchsorted(self.offsets, element, side='right')) - 1


def pieces_bounds(pieces):
    """(low, high) of the pieces' world bounds, float64, or None for no element."""
    bounds = [piece.world_bounds() for piece in pieces if piece.size]
    if not bounds:
        return None
    return np.min([low for low, _ in bounds], axis=0), np.max([high for _, high in bounds], axis=0)


def pieces_frame(pieces):
    """The frame of the pieces' world bounds."""
    bounds = pieces_bounds(pieces)
    return IDENTITY if bounds is None else Frame.around(*bounds)


class WorldArrays:
    """Positions in ``frame`` (world space by default) and normals, (3, N) each, used as they
    are; ``spacing``: the size of the faces around them (``vertex_spacing``); ``faces``: unit
    face normals (3, N) as ``MeshPieces.faces`` gives them, or None; ``starts``: the
    directions (3, N) their rays start off along (``ray_start_directions``), or None: the normals."""

    def __init__(self, positions, normals, frame=IDENTITY, spacing=0.0, faces=None, starts=None):
        if positions.ndim != 2 or positions.shape[0] != 3 or positions.shape != normals.shape:
            raise ValueError(f"positions and normals must both be (3, N), not {positions.shape} and {normals.shape}")
        self.positions, self.normals, self.frame, self.spacing = positions, normals, frame, spacing
        self.size = positions.shape[1]
        self.face_normals = faces
        self.leaning = faces is not None
        self.starts = normals if starts is None else starts

    def fill(self, start, stop, buffers):
        return self.positions[:, start:stop], self.normals[:, start:stop]

    def frame_bounds(self):
        """(low, high) of the positions, float64."""
        return self.positions.min(axis=1).astype(np.float64), self.positions.max(axis=1).astype(np.float64)

    def faces(self, start, stop, buffers):
        return None if self.face_normals is None else self.face_normals[:, start:stop]

    def start_offsets(self, start, stop, buffers, positions):
        """Off along the unit start directions, ``ray_offsets`` of ``spacing``."""
        starts = self.starts[:, start:stop]
        length = np.sqrt(np.einsum('ij,ij->j', starts, starts))
        spacing = self.spacing[start:stop] if np.ndim(self.spacing) else np.full(length.shape, self.spacing, np.float32)
        return starts / np.where(length > 0.0, length, 1.0) * ray_offsets(positions, spacing)
