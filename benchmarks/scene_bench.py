# SPDX-License-Identifier: GPL-3.0-or-later
"""End-to-end bakes on real and generated meshes, against Blender's own I/O floor, and the
alternatives: Cycles at 1 sample and a per-vertex mathutils loop."""

import math
import resource
import statistics
import tempfile
import time
import tracemalloc

import bpy
import numpy as np
from mathutils import Vector

from lambert_bake.kernels.methods import MethodSpec
from lambert_bake.engine import BakeSettings, bake
from lambert_bake.engine.scene.geometry_cache import CACHE
from shared_data import DRAGON, SPONZA, data_directory, import_mesh_file

REBAKE_SPECS = [MethodSpec('REFERENCE'), MethodSpec('SQRT_TABLE', 2001), MethodSpec('INTEGRATED', 2001),
                MethodSpec('FAST_RSQRT')]
GRID_SIZES = (10_000, 100_000, 1_000_000, 10_000_000)


def grid_mesh(name, vertices):
    """A wavy square grid of about ``vertices`` vertices, built from arrays."""
    side = int(round(math.sqrt(vertices)))
    x, y = np.meshgrid(np.linspace(-10, 10, side, dtype=np.float32), np.linspace(-10, 10, side, dtype=np.float32))
    z = 0.6 * np.sin(0.9 * x) * np.cos(0.7 * y)
    positions = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float32)
    rows = np.arange(side - 1)
    base = (rows[:, None] * side + rows[None, :]).ravel()
    quads = np.stack([base, base + 1, base + side + 1, base + side], axis=1).astype(np.int32)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(positions))
    mesh.vertices.foreach_set('co', positions.ravel())
    mesh.loops.add(quads.size)
    mesh.loops.foreach_set('vertex_index', quads.ravel())
    mesh.polygons.add(len(quads))
    mesh.polygons.foreach_set('loop_start', np.arange(0, quads.size, 4, dtype=np.int32))
    mesh.update(calc_edges=True)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return [obj]


def scenes():
    """(name, builder) for every mesh of the run; a builder fills an empty file and returns its objects."""
    found = []
    for name, relative in (("Crytek Sponza", SPONZA), ("Stanford dragon", DRAGON)):
        path = data_directory() / relative
        if path.exists():
            found.append((name, lambda path=path: import_mesh_file(path, tempfile.mkdtemp())))
    found += [(f"grid {size:,}", lambda size=size: grid_mesh("Grid", size)) for size in GRID_SIZES]
    return found


def add_three_lights(objects):
    """A point light above the middle, a sun from the side, a spot aimed at the middle; all
    hard (radius and angle 0), where the paper's methods apply."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    low = Vector([min(c[i] for c in corners) for i in range(3)])
    high = Vector([max(c[i] for c in corners) for i in range(3)])
    centre, size = (low + high) / 2, max((high - low).length, 1e-3)
    scene = bpy.context.scene
    placed = []
    for kind, offset, energy in (('POINT', (0.1, -0.2, 0.45), 50.0), ('SUN', None, 3.0),
                                 ('SPOT', (-0.4, 0.3, 0.5), 80.0)):
        light = bpy.data.objects.new(kind.title(), bpy.data.lights.new(kind.title(), kind))
        light.data.energy = energy * (size * size if kind != 'SUN' else 1.0)
        if kind != 'SUN':
            light.data.shadow_soft_size = 0.0
            light.location = centre + Vector(offset) * size
            light.rotation_euler = (centre - light.location).to_track_quat('-Z', 'Y').to_euler()
            if kind == 'SPOT':
                light.data.spot_size = 1.4
        else:
            light.data.angle = 0.0
            light.rotation_euler = (0.6, 0.3, 0.8)
        scene.collection.objects.link(light)
        placed.append(light)
    bpy.context.view_layer.update()
    return placed


def select(objects):
    bpy.context.view_layer.update()   # objects just linked have no base to select before it
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = objects[0]


def io_floor(objects):
    """Blender's own I/O floor: read positions and normals once, write one float color
    attribute and tag the mesh, for every object."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in objects:
        mesh = obj.evaluated_get(depsgraph).data
        count = len(mesh.vertices)
        positions = np.empty(count * 3, np.float32)
        mesh.attributes['position'].data.foreach_get('vector', positions)
        normals = np.empty(count * 3, np.float32)
        mesh.vertex_normals.foreach_get('vector', normals)
        colors = obj.data.color_attributes.get("Floor") or obj.data.color_attributes.new("Floor", 'FLOAT_COLOR', 'POINT')
        colors.data.foreach_set('color', np.ones(count * 4, np.float32))
        obj.data.update()


def timed(function):
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def end_to_end(name, builder, rounds, progress=print):
    """The light model's figures, without shadows (``shadow_bench`` has those)."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    bpy.context.scene.lambert_bake.shadows = False
    objects = builder()
    add_three_lights(objects)
    select(objects)
    vertices = sum(len(obj.data.vertices) for obj in objects)
    settings = BakeSettings(shadows=False)
    first, floors = [], []
    for _ in range(rounds):
        # Each write drops Blender's normals, so each first bake and each floor recompute them.
        CACHE.clear()
        first.append(timed(lambda: bake(bpy.context, settings)))
        floors.append(timed(lambda: io_floor(objects)))
    rebakes = {}
    for spec in REBAKE_SPECS:
        method_settings = BakeSettings(method=spec.method, table_size=spec.table_size, shadows=False)
        bake(bpy.context, method_settings)
        rebakes[spec.label] = statistics.median(timed(lambda: bake(bpy.context, method_settings))
                                                for _ in range(rounds))
    modes = workflow_modes(rounds)
    live_hz = live_rate(objects, rounds * 4)
    memory = first_bake_memory(settings)
    operator_ms = timed(lambda: bpy.ops.lambert_bake.bake()) * 1000.0
    progress(f"  end to end: {name} ({vertices:,} vertices) done")
    return {'mesh': name, 'objects': len(objects), 'vertices': vertices,
            'first_bake_ms': statistics.median(first) * 1000.0, 'floor_ms': statistics.median(floors) * 1000.0,
            'first_vs_floor': statistics.median(first) / statistics.median(floors),
            'rebake_ms': {label: seconds * 1000.0 for label, seconds in rebakes.items()},
            'modes_ms': modes, 'operator_ms': operator_ms, 'live_hz': live_hz, **memory}, objects


WORKFLOW_MODES = {
    'plain': {},
    'multiply': {'blend_mode': 'MULTIPLY'},
    'add': {'blend_mode': 'ADD'},
    'alpha': {'channel': 'A'},
    'multiply into alpha': {'blend_mode': 'MULTIPLY', 'channel': 'A'},
    'normalize': {'normalize': True},
}


def workflow_modes(rounds):
    """Median re-bake ms of each blend and channel mode, into one attribute that already
    exists (what they blend with), the modes taken in turn each round so that they see the
    same machine."""
    times = {mode: [] for mode in WORKFLOW_MODES}
    for _ in range(rounds):
        for mode, options in WORKFLOW_MODES.items():
            settings = BakeSettings(shadows=False, attribute_name="Modes", **options)
            times[mode].append(timed(lambda: bake(bpy.context, settings)))
    return {mode: statistics.median(values) * 1000.0 for mode, values in times.items()}


def live_rate(objects, cycles):
    """Live relighting's rate: a light moves, the depsgraph evaluates (as a redraw would), the
    handler asks for a re-bake and the timer runs it; cycles per second."""
    from lambert_bake.engine.bake import live
    select(objects)
    bpy.ops.lambert_bake.live_toggle()
    light = next(obj for obj in bpy.context.scene.objects if obj.type == 'LIGHT' and obj.data.type == 'POINT')
    start = time.perf_counter()
    for step in range(cycles):
        light.location.x += 0.01 * (1 if step % 2 else -1)
        bpy.context.evaluated_depsgraph_get()
        live.run_pending()
    rate = cycles / (time.perf_counter() - start)
    bpy.ops.lambert_bake.live_toggle()
    return rate


def first_bake_memory(settings):
    """Peak memory a first bake allocates beyond the mesh it keeps (the geometry cache) and
    its output (RGBA per element of a batch), from tracemalloc, which numpy reports to; and
    how much the bake raised the process's peak resident memory (Blender's own allocations
    too: the ray engine's meshes and their ray-casting tree)."""
    CACHE.clear()
    process_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    result = bake(bpy.context, settings)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    kept = CACHE.nbytes()
    output = result.largest_batch * 4 * 4
    process_growth = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - process_peak) * 1024   # kB on Linux
    return {'peak_mb': peak / 2**20, 'kept_mb': kept / 2**20, 'output_mb': output / 2**20,
            'temporary_mb': (peak - kept - output) / 2**20, 'process_peak_growth_mb': process_growth / 2**20}


def cycles_bake(objects):
    """Cycles' DIFFUSE bake with the DIRECT pass into a color attribute, at 1 sample."""
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = 1
    scene.cycles.device = 'CPU'
    scene.world = None
    for obj in objects:
        colors = obj.data.color_attributes
        colors.active_color = colors.get("Cycles") or colors.new("Cycles", 'FLOAT_COLOR', 'POINT')
    select(objects)
    return timed(lambda: bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT'}, target='VERTEX_COLORS'))


def mathutils_loop(objects, lights, vertex_budget):
    """How older add-ons bake: a Python loop over vertices with mathutils, then a loop that
    writes each color.  Runs until ``vertex_budget`` vertices are done; returns the seconds
    per vertex of the computing loop and of the writing loop, and the vertices done."""
    records = []
    for light in lights:
        data = light.data
        matrix = light.matrix_world
        records.append((data.type, matrix.translation.copy(), (matrix.to_3x3() @ Vector((0, 0, 1))).normalized(),
                        Vector(data.color) * data.energy,
                        math.cos(data.spot_size / 2) if data.type == 'SPOT' else 0.0,
                        data.spot_blend if data.type == 'SPOT' else 0.0))
    done, computing, writing = 0, 0.0, 0.0
    for obj in objects:
        start = time.perf_counter()
        colors = _loop_colors(obj, records)
        computed = time.perf_counter()
        attribute = obj.data.color_attributes.get("Loop") or obj.data.color_attributes.new("Loop", 'FLOAT_COLOR',
                                                                                         'POINT')
        for element, color in zip(attribute.data, colors):
            element.color = color
        computing += computed - start
        writing += time.perf_counter() - computed
        done += len(colors)
        if done >= vertex_budget:
            break
    return computing / done, writing / done, done


def _loop_colors(obj, records):
    matrix = obj.matrix_world
    normal_matrix = matrix.to_3x3().inverted_safe().transposed()
    colors = []
    for vertex in obj.data.vertices:
        position = matrix @ vertex.co
        normal = (normal_matrix @ vertex.normal).normalized()
        total = Vector((0.0, 0.0, 0.0))
        for kind, location, axis, rgb, cos_half, blend in records:
            if kind == 'SUN':
                total += rgb * (max(normal.dot(axis), 0.0) / math.pi)
                continue
            r = location - position
            d2 = max(r.length_squared, 1e-12)
            value = max(normal.dot(r), 0.0) / math.sqrt(d2) / d2 / (4 * math.pi ** 2)
            if kind == 'SPOT':
                t = ((-r.normalized()).dot(-axis) - cos_half) / max((1 - cos_half) * blend, 1e-9)
                t = min(max(t, 0.0), 1.0)
                value *= t * t * (3 - 2 * t)
            total += rgb * value
        colors.append((total.x, total.y, total.z, 1.0))
    return colors
