# SPDX-License-Identifier: GPL-3.0-or-later
"""Shadows: what they cost, and Cycles beside them at equal error.

- Hard lights on the Crytek Sponza (its 393 objects): the first bake with shadows (Blender
  computes normals, the ray engine builds its tree) and without, the rays cast, a re-bake;
  Cycles' 1-sample bake of the same objects, then of the same scene joined into one object
  (Cycles prepares the scene again per baked object, so the separate objects flatter us).
  On the joined mesh, in face corners (the model is flat-shaded: Cycles lights a vertex by
  averaging its corners), every bake's error against the exact one, Cycles' three one-light
  1-sample bakes summed; Cycles with all lights at once picks one per sample, so it needs
  samples to get there.
- Soft lights on the Stanford bunny sitting on a floor, one light at a time: the error
  against Cycles at ``REFERENCE_SAMPLES`` of Lambert Bake at two sample counts and of Cycles
  at ``CYCLES_SAMPLES``, and the time of each; Cycles' time at Lambert Bake's error.
- Live relighting with shadows, one light moving.

Cycles' time at an error between two measured sample counts is interpolated (the error as a
power of the samples, the time linear in them).  The error is the mean absolute difference
over the mean, over the elements whose reference
exceeds 1 % of its maximum (the reference's own noise is in every figure).
"""

import math
import statistics
import tempfile

import bpy
import numpy as np
from mathutils import Vector

from lambert_bake.engine import BakeSettings, bake
from lambert_bake.engine.scene.geometry_cache import CACHE
from lambert_bake.engine.rays import raycast as ray_engine
from scene_bench import add_three_lights, live_rate, scenes, select, timed
from shared_data import BUNNY, data_directory, import_mesh_file

CYCLES_SAMPLES = (1, 4, 16, 64, 256)
REFERENCE_SAMPLES = 1024
OUR_SAMPLES = (BakeSettings.shadow_samples, 4 * BakeSettings.shadow_samples)
SOFT_LIGHTS = [
    ("area square 1 m, 1 m above", 'AREA', dict(shape='SQUARE', size=1.0), 2.5),
    ("area disk 1 m, 8 m above", 'AREA', dict(shape='DISK', size=1.0), 9.5),
    ("point, radius 0.25 m", 'POINT', dict(shadow_soft_size=0.25), 3.0),
    ("sun, angle 4 degrees", 'SUN', dict(angle=math.radians(4.0)), None),
]


# --- measuring ----------------------------------------------------------------------

def relative_error(values, reference, judged=None):
    """The mean absolute error over the mean, on ``judged`` elements (by default those whose
    reference exceeds 1 % of its maximum)."""
    judged = reference > 0.01 * reference.max() if judged is None else judged
    return float(np.abs(values[judged] - reference[judged]).mean() / reference[judged].mean())


def read_rgb(objects, name):
    """The red, green and blue of a color attribute over ``objects``, one array (n, 3), float64."""
    parts = []
    for obj in objects:
        data = obj.data.color_attributes[name].data
        rgba = np.empty(len(data) * 4, np.float32)
        data.foreach_get('color', rgba)
        parts.append(rgba.reshape(-1, 4)[:, :3].astype(np.float64))
    return np.concatenate(parts)


def read_red(objects, name):
    """The red channel of a color attribute over ``objects``, one array, float64."""
    return read_rgb(objects, name)[:, 0]


def first_bake(settings, rounds):
    """Median seconds of a bake that reads every mesh afresh (Blender computes normals)."""
    times = []
    for _ in range(rounds):
        CACHE.clear()
        times.append(timed(lambda: bake(bpy.context, settings)))
    return statistics.median(times)


def counted_rays(function):
    """``function()``'s rays through the ray engine, counted."""
    cast = ray_engine.RayEngine.cast
    count = [0]

    def counting(engine, origins, directions, lengths):
        count[0] += len(origins)
        return cast(engine, origins, directions, lengths)
    ray_engine.RayEngine.cast = counting
    try:
        function()
    finally:
        ray_engine.RayEngine.cast = cast
    return count[0]


def cycles_setup(samples):
    scene = bpy.context.scene
    scene.render.engine, scene.world = 'CYCLES', None
    scene.cycles.device, scene.cycles.samples = 'CPU', samples
    scene.cycles.use_adaptive_sampling = False   # every sample taken: a reference's noise is its count's


def fresh_cycles_attribute(objects, domain):
    """An empty "Cycles" color attribute on each of ``objects``, active for Cycles to bake
    into, and the objects selected."""
    for obj in objects:
        colors = obj.data.color_attributes
        if "Cycles" in colors:
            colors.remove(colors["Cycles"])
        colors.active_color = colors.new("Cycles", 'FLOAT_COLOR', domain)
    select(objects)


def cycles_bake(objects, samples, domain='POINT', lights=None):
    """Seconds of Cycles' DIFFUSE/DIRECT bake into "Cycles" on ``objects``, with ``lights``
    only (default: all), and its red channel."""
    cycles_setup(samples)
    every = [obj for obj in bpy.context.scene.objects if obj.type == 'LIGHT']
    for light in every:
        light.hide_render = lights is not None and light not in lights
    fresh_cycles_attribute(objects, domain)
    seconds = timed(lambda: bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT'}, target='VERTEX_COLORS'))
    for light in every:
        light.hide_render = False
    return seconds, read_red(objects, "Cycles")


def ours(objects, settings, rounds=3):
    """Median seconds of a first bake of ``objects`` and its red channel."""
    select(objects)
    seconds = first_bake(settings, rounds)
    return seconds, read_red(objects, settings.attribute_name)


def at_equal_error(error, rows):
    """Cycles' samples and seconds at ``error``: between the two measured ``rows`` around it
    (error a power of the samples, time linear in them), or beyond the last two; and whether
    it lies beyond what was measured."""
    below = next((index for index, row in enumerate(rows) if row['error'] <= error), None)
    if below == 0:
        return rows[0]['samples'], rows[0]['seconds'], False
    fewer, more = (rows[below - 1], rows[below]) if below is not None else (rows[-2], rows[-1])
    if more['error'] >= fewer['error']:   # noise no longer falls: no sample count gets there
        return math.inf, math.inf, True
    power = math.log(fewer['error'] / more['error']) / math.log(more['samples'] / fewer['samples'])
    samples = fewer['samples'] * (fewer['error'] / error) ** (1.0 / power)
    per_sample = (more['seconds'] - fewer['seconds']) / (more['samples'] - fewer['samples'])
    return samples, fewer['seconds'] + per_sample * (samples - fewer['samples']), below is None


def cycles_rows(objects, exact, domain, lights=None):
    rows = []
    for samples in CYCLES_SAMPLES:
        seconds, values = cycles_bake(objects, samples, domain, lights)
        rows.append({'samples': samples, 'seconds': seconds, 'error': relative_error(values, exact)})
    return rows


# --- hard lights on the Sponza ------------------------------------------------------

def hard_lights(objects, rounds, with_cycles, progress=print):
    """Figures for three hard lights (point, sun, spot) with shadows on the Sponza's objects;
    with Cycles, the scene is then joined into one object (the objects are gone after)."""
    lights = [obj for obj in bpy.context.scene.objects if obj.type == 'LIGHT']
    select(objects)
    shadowed, unshadowed = BakeSettings(shadows=True), BakeSettings(shadows=False)
    rays = counted_rays(lambda: bake(bpy.context, shadowed))
    row = {'objects': len(objects), 'vertices': sum(len(obj.data.vertices) for obj in objects), 'lights': len(lights),
           'rays': rays, 'first_bake_ms': first_bake(shadowed, rounds) * 1000.0,
           'unshadowed_first_bake_ms': first_bake(unshadowed, rounds) * 1000.0,
           'rebake_ms': statistics.median(timed(lambda: bake(bpy.context, shadowed)) for _ in range(rounds)) * 1000.0}
    progress("  shadows: Sponza bakes done")
    if not with_cycles:
        return row
    progress("  shadows: Cycles on the Sponza's separate objects, then joined (minutes)")
    row['cycles_separate_ms'] = cycles_bake(objects, 1)[0] * 1000.0
    select(objects)
    bpy.ops.object.join()
    joined = [bpy.context.active_object]
    row['cycles_joined_ms'] = cycles_bake(joined, 1)[0] * 1000.0
    row['joined'] = joined_errors(joined, lights, shadowed)
    return row


def joined_errors(joined, lights, shadowed):
    """Face-corner errors on the joined Sponza against the sum of one-light 1-sample bakes."""
    exact, exact_seconds = 0.0, 0.0
    for light in lights:
        seconds, values = cycles_bake(joined, 1, 'CORNER', [light])
        exact, exact_seconds = exact + values, exact_seconds + seconds
    corners = BakeSettings(shadows=True, domain='CORNER', attribute_name="LambertBake Corners")
    seconds, values = ours(joined, corners)
    error = relative_error(values, exact)
    rows = cycles_rows(joined, exact, 'CORNER')
    samples, cycles_seconds, extrapolated = at_equal_error(error, rows)
    return {'corners': len(exact), 'exact_cycles_ms': exact_seconds * 1000.0, 'ours_ms': seconds * 1000.0,
            'ours_error': error, 'cycles': rows, 'equal_error_samples': samples,
            'equal_error_ms': cycles_seconds * 1000.0, 'equal_error_extrapolated': extrapolated,
            'speedup': cycles_seconds / seconds}


# --- soft lights on the bunny -------------------------------------------------------

def bunny_stage():
    """The Stanford bunny (1.5 m tall, Z up) sitting on a 4 m floor of 10,000 vertices."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    bunny = import_mesh_file(data_directory() / BUNNY, tempfile.mkdtemp())[0]
    bunny.rotation_euler, bunny.scale = (math.pi / 2, 0.0, 0.0), (10.0, 10.0, 10.0)
    bpy.context.view_layer.update()
    lowest = min((bunny.matrix_world @ Vector(corner)).z for corner in bunny.bound_box)
    bunny.location.z -= lowest
    bunny.data.shade_smooth()   # as scanned: Cycles would light it by its faces otherwise
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=99, y_subdivisions=99, size=4.0)
    return [bunny, bpy.context.active_object]


def add_soft_light(kind, shape, height):
    light = bpy.data.objects.new(kind.title(), bpy.data.lights.new(kind.title(), kind))
    for name, value in shape.items():
        setattr(light.data, name, value)
    if kind == 'SUN':
        light.data.energy = 3.0
        light.rotation_euler = (0.5, 0.2, 0.7)
    else:
        light.data.energy = 100.0 * height * height
        light.location = (0.4, -0.3, height)
        light.rotation_euler = (-light.location).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.scene.collection.objects.link(light)
    return light


def soft_lights(progress=print):
    """One row per soft light: Lambert Bake's and Cycles' errors and times."""
    rows = []
    for label, kind, shape, height in SOFT_LIGHTS:
        objects = bunny_stage()
        add_soft_light(kind, shape, height)
        reference_seconds, reference = cycles_bake(objects, REFERENCE_SAMPLES)
        ours_rows = []
        for samples in OUR_SAMPLES:
            seconds, values = ours(objects, BakeSettings(shadows=True, shadow_samples=samples))
            ours_rows.append({'samples': samples, 'seconds': seconds, 'error': relative_error(values, reference)})
        cycles = cycles_rows(objects, reference, 'POINT')
        default = next(row for row in ours_rows if row['samples'] == BakeSettings.shadow_samples)
        samples, cycles_seconds, extrapolated = at_equal_error(default['error'], cycles)
        rows.append({'light': label, 'elements': len(reference), 'reference_samples': REFERENCE_SAMPLES,
                     'reference_ms': reference_seconds * 1000.0,
                     'ours': ours_rows, 'cycles': cycles, 'equal_error_samples': samples,
                     'equal_error_ms': cycles_seconds * 1000.0, 'equal_error_extrapolated': extrapolated,
                     'speedup': cycles_seconds / default['seconds']})
        progress(f"  shadows: soft light '{label}' done")
    return rows


# --- live relighting, and the whole section ---------------------------------------

def lit_scene(builder):
    """An empty file, the builder's objects and three hard lights with shadows on."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    objects = builder()
    add_three_lights(objects)
    bpy.context.scene.lambert_bake.shadows = True
    return objects


def figures(rounds, with_cycles, progress=print):
    """The section's figures: ``sponza`` (hard lights), ``soft`` (with Cycles only) and ``live``
    (one point light moving, rates in Hz), for the meshes there are."""
    builders = dict(scenes())
    result = {'live': {}}
    for name in ("grid 100,000", "Crytek Sponza"):
        if name in builders:
            result['live'][name] = live_rate(lit_scene(builders[name]), rounds * 4)
    progress("  shadows: live relighting done")
    if "Crytek Sponza" in builders:
        result['sponza'] = hard_lights(lit_scene(builders["Crytek Sponza"]), rounds, with_cycles, progress)
    if with_cycles and (data_directory() / BUNNY).exists():
        result['soft'] = soft_lights(progress)
    return result
