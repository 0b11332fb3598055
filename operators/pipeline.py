# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake, from scene to attributes: check everything, then read, shade and write.

Every check runs before the first write, so bad input leaves the file untouched.
This is the one bake procedure; the operator, and later comparison, live update and
the command line, call it.
"""

from dataclasses import dataclass, field
import time

from ..kernels.methods import build_kernel
from ..kernels.shading import shade
from .attributes import check_target, write_colors
from .errors import BakeError
from .scene_data import domain_size, evaluated_mesh, read_geometry, scene_lights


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
    evaluated: object
    mesh: object
    replace: bool


def bake(context, settings, objects=None, progress=None):
    """Bake ``objects`` (default: the selected objects) and return a BakeResult.

    ``progress(done, total)`` is called after each object.  Raises BakeError, having
    changed nothing, when the input is bad.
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
    result.lights = len(lights)
    for done, target in enumerate(targets, 1):
        count = domain_size(target.mesh, settings.domain)
        if count:
            positions, normals = read_geometry(target.evaluated, target.mesh, settings.domain)
            rgba = shade(positions, normals, lights, kernel, settings.intensity, settings.ambient)
            write_colors(target.obj.data, settings.attribute_name, settings.domain, settings.color_type,
                         rgba, target.replace)
            result.objects.append(target.obj.name)
            result.elements += count
        if progress:
            progress(done, len(targets))
    result.milliseconds = (time.perf_counter() - start) * 1000.0
    return result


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
    evaluated, evaluated_data = evaluated_mesh(obj, depsgraph)
    replace = check_target(mesh, settings.attribute_name, settings.domain, settings.color_type,
                           settings.replace)
    return _Target(obj, evaluated, evaluated_data, replace)
