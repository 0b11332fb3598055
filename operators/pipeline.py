# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake, from scene to attributes: check everything, then read, shade and write.

Every check runs before the first write, so bad input leaves the file untouched.
This is the one bake procedure; the operator, and later comparison, live update and
the command line, call it.
"""

from dataclasses import dataclass, field
import time

import numpy as np

from ..kernels.methods import build_kernel
from ..kernels.shading import Shader
from .attributes import check_target, write_colors
from .errors import BakeError
from .scene_data import domain_size, evaluated_mesh, read_geometry, scene_lights

# Meshes are shaded together up to this many elements, then written, then the next group.
BATCH_ELEMENTS = 1 << 20


@dataclass
class BakeResult:
    objects: list = field(default_factory=list)
    elements: int = 0
    lights: int = 0
    milliseconds: float = 0.0
    warnings: list = field(default_factory=list)

    def summary(self, settings):
        unit = "vertices" if settings.domain == 'POINT' else "face corners"
        method = settings.method
        if method != 'REFERENCE':
            method += f" ({settings.table_size:,} entries, {settings.rounding.lower()})"
        return (f"Baked {self.elements:,} {unit} on {len(self.objects)} object(s) from {self.lights} "
                f"light(s) with {method} in {self.milliseconds:.1f} ms")


@dataclass
class _Target:
    obj: object
    evaluated_object: object
    evaluated_mesh: object
    replace: bool
    size: int


def bake(context, settings, objects=None, progress=None):
    """Bake ``objects`` (default: the selected objects) and return a BakeResult.

    ``progress(done, total)`` is called after each object is read and after each is
    written (``total`` is twice the objects).  Raises BakeError, having changed nothing,
    when the input is bad.
    """
    start = time.perf_counter()
    try:
        kernel = build_kernel(settings.method, settings.table_size, settings.rounding)
    except ValueError as error:
        raise BakeError(str(error)) from None
    result = BakeResult()
    meshes = _mesh_objects(context, objects, result.warnings)
    depsgraph = context.evaluated_depsgraph_get()
    lights = scene_lights(context.view_layer, depsgraph)
    if not lights:
        raise BakeError("No lights: add a light that is visible in the view layer and enabled for render")
    targets = [_check(obj, depsgraph, settings) for obj in meshes]
    # A mesh without vertices gets nothing written, not even an empty attribute.
    targets = [target for target in targets if target.size]
    shader = Shader(kernel, lights, settings.intensity, settings.ambient)
    result.lights = len(lights)
    steps = _Progress(progress, 2 * len(targets))
    for batch in _batches(targets):
        _bake_batch(batch, settings, shader, steps)
        result.objects += [target.obj.name for target in batch]
        result.elements += sum(target.size for target in batch)
    result.milliseconds = (time.perf_counter() - start) * 1000.0
    return result


def _batches(targets):
    """Consecutive groups of about BATCH_ELEMENTS: one kernel pass for many small meshes,
    and memory bounded by the largest mesh for big ones."""
    batch, size = [], 0
    for target in targets:
        batch.append(target)
        size += target.size
        if size >= BATCH_ELEMENTS:
            yield batch
            batch, size = [], 0
    if batch:
        yield batch


def _bake_batch(batch, settings, shader, steps):
    offsets = np.concatenate(([0], np.cumsum([target.size for target in batch])))
    positions = np.empty((3, offsets[-1]), np.float32)
    normals = np.empty((3, offsets[-1]), np.float32)
    for target, start, stop in zip(batch, offsets, offsets[1:]):
        read_geometry(target.evaluated_object, target.evaluated_mesh, settings.domain,
                      positions[:, start:stop], normals[:, start:stop])
        steps.advance()
    rgba = shader.shade(positions, normals)
    for target, start, stop in zip(batch, offsets, offsets[1:]):
        write_colors(target.obj.data, settings.attribute_name, settings.domain, settings.color_type,
                     rgba[start:stop], target.replace)
        steps.advance()


class _Progress:
    def __init__(self, callback, total):
        self.callback, self.total, self.done = callback, total, 0

    def advance(self):
        self.done += 1
        if self.callback:
            self.callback(self.done, self.total)


def _mesh_objects(context, objects, warnings):
    """The mesh objects to bake, one per mesh, with warnings for what is skipped."""
    candidates = list(context.selected_objects if objects is None else objects)
    meshes, owners = [], {}
    for obj in sorted(candidates, key=lambda o: (o != context.active_object, o.name)):
        if obj.type != 'MESH':
            warnings.append(f"Skipped '{obj.name}': it is a {obj.type.lower()}, not a mesh")
        elif obj.data.name_full in owners:
            warnings.append(f"Skipped '{obj.name}': it shares its mesh with '{owners[obj.data.name_full]}', "
                            f"which was baked")
        else:
            owners[obj.data.name_full] = obj.name
            meshes.append(obj)
    if not meshes:
        raise BakeError("No mesh selected: select the mesh objects to bake")
    return meshes


def _check(obj, depsgraph, settings):
    mesh = obj.data
    if not mesh.is_editable:
        raise BakeError(f"Object '{obj.name}': its mesh '{mesh.name}' is linked from a library or "
                        f"otherwise not editable; make it local first")
    evaluated_object, evaluated_data = evaluated_mesh(obj, depsgraph)
    replace = check_target(mesh, settings.attribute_name, settings.domain, settings.color_type,
                           settings.replace)
    return _Target(obj, evaluated_object, evaluated_data, replace, domain_size(mesh, settings.domain))
