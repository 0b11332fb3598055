# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison (``compare``): every chosen method through the bake's own stages, measured.
See docs/design.md."""

from contextlib import contextmanager
from dataclasses import dataclass, replace
import shutil
import time

import bpy
import numpy as np

from ...kernels.benchmark import round_robin
from ...kernels.methods import MethodSpec, ground_truth_kernel
from ...kernels.shading import world_arrays
from ..errors import BakeError
from ...kernels.rays import finished
from ..bake import pipeline
from ..rays.visibility import Engines
from . import figures, files, images, reports
from .renders import RESOLUTION, preserved_render_settings, render_to, scene_camera, setup_attribute_render

ATTRIBUTE_PREFIX = "LambertBake_"
TIMING_RUNS = 5
LIGHT_CAST, RENDERS = 0.4, 0.7   # a comparison's progress once its light is cast, and when rendering starts
KERNEL_ROUNDS_PER_RUN = 3  # kernels are cheap: time them more often than the writes
ANTI_ALIASING = 'OFF'  # every pixel is the attribute's color at that point, nothing blended


def attribute_name(spec):
    """Where a compared method's bake goes: LambertBake_REFERENCE, LambertBake_INTEGRATED_21, ..."""
    return ATTRIBUTE_PREFIX + spec.key


@dataclass
class MethodRun:
    spec: MethodSpec
    attribute: str
    kernel_ms: list
    end_to_end_ms: list
    vertex_mean_abs_error: float
    vertex_max_abs_error: float
    difference: images.ImageDifference = None


def checked_specs(specs):
    """The list to run: REFERENCE first (it is the baseline), each entry valid, no repeats."""
    if not specs:
        raise BakeError("The method list is empty: add at least one method to compare")
    for number, spec in enumerate(specs, 1):
        try:
            pipeline.checked_kernel(spec.method, spec.table_size, spec.rounding)
        except BakeError as error:
            raise BakeError("Method {number} of the list ({label}): {problem}", number=number, label=spec.label,
                            problem=error.message) from None
    # Keyed by name: REFERENCE has no table, whatever size an entry carries.
    return list({spec.key: spec for spec in [MethodSpec('REFERENCE')] + list(specs)}.values())


def compare(context, settings, specs, directory, keep_attributes=True, runs=TIMING_RUNS, objects=None,
            light_names=None):
    """Run the comparison on ``objects`` (default: the selected ones); returns (folder, report).
    Raises BakeError before any work on bad input."""
    return finished(compare_steps(context, settings, specs, directory, keep_attributes, runs, objects, light_names))


def compare_steps(context, settings, specs, directory, keep_attributes=True, runs=TIMING_RUNS, objects=None,
                  light_names=None):
    """``compare`` as steps (``Job``): yields ``(what, fraction done)``; closed before its end,
    it leaves the scene, its attributes and the output folder as they were."""
    settings.check()
    specs = checked_specs(specs)
    # The methods differ in lighting only: an AO setting compares the lighting.
    settings = replace(settings, color_type='FLOAT_COLOR', bake_type='LIGHTING', blend_mode='REPLACE', channel='RGB',
                       normalize=False)
    names = [attribute_name(spec) for spec in specs]
    yield "Reading the scene", 0.0
    with Engines() as engines:
        start = time.perf_counter()
        warnings = []
        meshes = pipeline.bake_candidates(context, objects, warnings)
        _refuse_other_kinds(meshes, names)
        plan, (geometry,) = pipeline.read_scene(context, settings, meshes, warnings, attribute_names=names,
                                                light_names=light_names, rays=engines, batched=False)
        read_ms = (time.perf_counter() - start) * 1000.0
        if not plan.targets:
            raise BakeError("The selected meshes have no vertices to compare")
        images.openimageio()
        folder = files.new_run_folder(directory)
        try:
            with _scene_state(context, plan.targets, names, keep_attributes):
                report = yield from _run(context, settings, plan, geometry, engines, specs, folder, (runs, read_ms))
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        finally:
            pipeline.evaluate_own_writes(context)
    return files.finish_run_folder(folder), report


def _run(context, settings, plan, geometry, engines, specs, folder, timing):
    runs, read_ms = timing
    # Moved to world space once: every method, and the truth, shade the same arrays.
    source = world_arrays(geometry.source)
    truth_shader = pipeline.plan_shader(settings, plan, ground_truth_kernel())
    shaders = [pipeline.plan_shader(settings, plan, spec.build()) for spec in specs]
    # Shadows, the world's light and soft lights' closed forms are the same for every method:
    # computed once, timed apart, out of the kernels' times.
    start = time.perf_counter()
    light = pipeline.cast_light_steps(settings, plan, [geometry], truth_shader, engines)
    (visible,) = yield from pipeline.scaled(light, 0.05, LIGHT_CAST)
    terms = {'factors': visible.factors, 'world': visible.world, 'soft_values': shaders[0].soft_values(source)}
    visibility_ms = (time.perf_counter() - start) * 1000.0
    truth = geometry.source.outputs(pipeline.shade(truth_shader, geometry, source=source, factors=visible.factors,
                                                   world=visible.world))
    for shader in shaders:   # every value checked before the first is timed or written
        pipeline.shade(shader, geometry, source=source, **terms)
    kernel_ms = _kernel_times(shaders, source, terms, runs * KERNEL_ROUNDS_PER_RUN)
    measured = []
    for number, (spec, shader, times) in enumerate(zip(specs, shaders, kernel_ms)):
        yield f"Timing {spec.label}", LIGHT_CAST + (RENDERS - LIGHT_CAST) * number / len(specs)
        measured.append(_measure(spec, shader, times, source, terms, geometry, truth, settings, read_ms, runs))
    scene = context.scene
    camera_name = scene.camera.name if scene.camera else None
    setup_attribute_render(scene, RESOLUTION, ANTI_ALIASING)   # before framing: the fit takes its aspect
    with scene_camera(scene, [target.obj for target in plan.targets]):
        for number, spec in enumerate(specs):
            yield f"Rendering {spec.label}", RENDERS + (1.0 - RENDERS) * number / len(specs)
            for target in plan.targets:
                target.obj.data.color_attributes.active_color_name = attribute_name(spec)
            with files.written_atomically(folder / files.render_file(spec)) as partial:
                render_to(scene, partial)
    factor = _write_difference_images(folder, measured)
    scene_facts = reports.scene_facts(plan, geometry, settings, RESOLUTION, ANTI_ALIASING, camera_name)
    return reports.write_reports(folder, scene_facts, measured, read_ms, visibility_ms, runs, factor,
                                 images.openimageio().__version__)


def _kernel_times(shaders, source, terms, rounds):
    """Kernel times in ms, per shader, the shaders timed in turn round after round; ``terms``
    are ``shade``'s shared factors and soft values."""
    rgba = np.empty((source.size, 4), np.float32)
    seconds = round_robin({number: (lambda shader=shader: shader.shade(source, rgba, **terms))
                           for number, shader in enumerate(shaders)}, rounds)
    return [[value * 1000.0 for value in seconds[number]] for number in range(len(shaders))]


def _measure(spec, shader, kernel_ms, source, terms, geometry, truth, settings, read_ms, runs):
    """End-to-end times (kernel and attribute write, plus the shared read) and vertex errors."""
    rgba = np.empty((source.size, 4), np.float32)
    end_to_end_ms = []
    for _ in range(runs):
        start = time.perf_counter()
        shader.shade(source, rgba, **terms)
        written = geometry.source.outputs(rgba)
        pipeline.write(geometry, written, settings, attribute_name(spec))
        end_to_end_ms.append(read_ms + (time.perf_counter() - start) * 1000.0)
    error = np.abs(written[:, :3].astype(np.float64) - truth[:, :3])
    return MethodRun(spec, attribute_name(spec), kernel_ms, end_to_end_ms, float(error.mean()),
                     float(error.max()))


def _write_difference_images(folder, measured):
    """Compare each render with the reference's; write the masks, absolute differences
    (one scale for the whole run, stated in the report), the contact sheet and the chart."""
    reference = images.read_image(folder / files.render_file(measured[0].spec))
    renders = {run.spec: images.read_image(folder / files.render_file(run.spec)) for run in measured}
    for run in measured:
        run.difference = images.compare_images(renders[run.spec], reference)
    largest = max(run.difference.max_abs_diff for run in measured)
    factor = images.absdiff_factor(largest)
    cells = []
    for run in measured:
        mask = images.difference_mask(renders[run.spec], reference)
        images.write_image(mask, folder / files.mask_file(run.spec))
        images.write_image(images.absolute_difference(renders[run.spec], reference, factor),
                           folder / files.absdiff_file(run.spec))
        cells.append((run.spec.label, images.to_array(renders[run.spec]), False))
        cells.append((f"{run.spec.label} mask", images.to_array(mask), True))
    images.write_image(figures.contact_sheet(cells), folder / files.CONTACT_SHEET)
    return factor


def _held_colors(mesh, names):
    """What the color attributes ``names`` (an earlier comparison's) hold: name -> (type,
    domain, their stored values), for a run that fails or is cancelled to put back."""
    held = {}
    for name in names:
        attribute = mesh.color_attributes[name]
        field = 'color_srgb' if attribute.data_type == 'BYTE_COLOR' else 'color'   # bytes as stored
        values = np.empty(len(attribute.data) * 4, np.float32)
        attribute.data.foreach_get(field, values)
        held[name] = (attribute.data_type, attribute.domain, field, values)
    return held


def _put_back(mesh, held):
    """The held color attributes as they were, made again where the run overwrote them with
    another type or domain."""
    for name, (data_type, domain, field, values) in held.items():
        attribute = mesh.color_attributes.get(name)
        if attribute is None or (attribute.data_type, attribute.domain) != (data_type, domain):
            if name in mesh.attributes:
                mesh.attributes.remove(mesh.attributes[name])
            attribute = mesh.color_attributes.new(name, data_type, domain)
        attribute.data.foreach_set(field, values)


def _refuse_other_kinds(meshes, names):
    """A BakeError for an attribute of a compared name that is not a color attribute: a run
    could not put it back, so it is never overwritten."""
    for obj in meshes:
        for name in names:
            if name in obj.data.attributes and name not in obj.data.color_attributes:
                raise BakeError("Mesh '{mesh}' has an attribute '{name}' that is not a color attribute: Compare "
                                "writes its methods there; rename it", mesh=obj.data.name, name=name)


@contextmanager
def _scene_state(context, targets, names, keep_attributes):
    """Restore render settings, active and render colors, selection and the active object;
    remove the attributes this run created unless they are kept (and always when it fails)."""
    scene = context.scene
    view_layer = context.view_layer
    selected = [obj for obj in view_layer.objects if obj.select_get()]
    active = view_layer.objects.active
    images_before = set(bpy.data.images)
    colors = {target.obj.data: (target.obj.data.color_attributes.active_color_name,
                                target.obj.data.color_attributes.default_color_name) for target in targets}
    existing = {mesh: {name for name in names if name in mesh.attributes} for mesh in colors}
    held = {mesh: _held_colors(mesh, kept) for mesh, kept in existing.items()}
    failed = True
    try:
        with preserved_render_settings(scene):
            yield
        failed = False
    finally:
        for mesh, (active_name, default_name) in colors.items():
            if failed or not keep_attributes:   # a run that failed leaves no attribute of its own
                for name in names:
                    if name in mesh.attributes and name not in existing[mesh]:
                        mesh.attributes.remove(mesh.attributes[name])
            if failed:
                _put_back(mesh, held[mesh])
            # Names that no longer exist (an empty active name) restore as nothing active.
            mesh.color_attributes.active_color_name = active_name
            mesh.color_attributes.default_color_name = default_name
            mesh.update()
        for obj in view_layer.objects:
            obj.select_set(obj in selected)
        view_layer.objects.active = active
        for image in set(bpy.data.images) - images_before:  # the Render Result the renders made
            bpy.data.images.remove(image)
