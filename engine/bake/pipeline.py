# SPDX-License-Identifier: GPL-3.0-or-later
"""The bake, from scene to attributes, as named stages (plan, read, light, shade, blend and
write); ``bake`` runs them in turn.  See docs/design.md."""

from contextlib import ExitStack
from dataclasses import dataclass, field
from functools import reduce
import time

import numpy as np

from ...kernels.blending import clamped_rows, combined, largest_magnitude
from ...kernels.errors import InputError
from ...kernels.geometry import MAGNITUDE_LIMIT, MAX_MAGNITUDE, MeshPieces, pieces_frame, start_direction_steps
from ...kernels.lights import NotRepresentable
from ...kernels.methods import build_kernel
from ...kernels.rays import FACTOR_DTYPE, finished, passed_on
from ...kernels.shading import Shader
from ...kernels.world import light_term
from ..scene.attributes import check_target, existing_colors, write_colors
from ..errors import BakeError, Message
from ..scene.changes import CHANGES
from ..scene.geometry_cache import CACHE
from ..scene.rendered import read_as_rendered
from ..scene.objects import evaluated_mesh, read_topology, scene_lights
from ..scene.world import scene_world
from ..rays.casters import emitting
from ..rays.indirect import shares_world_rays, surface_light_steps
from ..rays.visibility import Engines, needed_blockers, occlusion_steps, visibility_steps

# Meshes are shaded together up to this many elements, then written, then the next group.
BATCH_ELEMENTS = 1 << 20
READ, SHADING, WRITING = 0.1, 0.9, 0.95   # a bake's progress when each stage starts (the rays between)


@dataclass
class BakeResult:
    objects: list = field(default_factory=list)
    elements: int = 0
    lights: int = 0
    world: str = None   # the world's name, when its light is baked
    normalization: float = None   # the factor Normalize scaled the bake by
    clamped: int = 0   # elements a Byte attribute clamped
    milliseconds: float = 0.0
    warnings: list = field(default_factory=list)
    largest_batch: int = 0  # elements shaded together at most: the output's size in memory

    def summary(self, settings):
        unit = Message("vertices") if settings.domain == 'POINT' else Message("face corners")
        baked = Message("Baked {count:,} {unit} on {objects} object(s)", count=self.elements, unit=unit,
                        objects=len(self.objects))
        if settings.bake_type == 'AO':
            return Message("{baked} with ambient occlusion ({rays} rays) in {time}", baked=baked,
                           rays=settings.world_samples, time=self._time())
        method = settings.method
        if method != 'REFERENCE':
            method = Message("{method} ({entries:,} entries, {rounding})", method=method,
                             entries=settings.table_size, rounding=settings.rounding.lower())
        world = Message(" and the world '{name}'", name=self.world) if self.world else ""
        if settings.bounces_light:
            world = Message("{world}, {bounces} bounce(s)", world=world, bounces=settings.bounces)
        return Message("{baked} from {lights} light(s){world} with {method} in {time}", baked=baked,
                       lights=self.lights, world=world, method=method, time=self._time())

    def _time(self):
        normalized = Message(", normalized by {factor:.4g}", factor=self.normalization) \
            if self.normalization is not None else ""
        return Message("{milliseconds:.1f} ms{normalized}", milliseconds=self.milliseconds, normalized=normalized)


@dataclass
class Target:
    """A mesh object that passed every check, with what its bake needs."""
    obj: object
    evaluated_object: object
    evaluated_mesh: object
    size: int
    overwrites: dict  # attribute name -> whether it overwrites an attribute of another kind


@dataclass
class BakePlan:
    targets: list
    lights: list
    warnings: list
    world: object = None   # a kernels.world.World, when the bake lights with it
    surfaces_light: bool = False   # whether casters' surfaces light the bake (they emit, or light bounces)


@dataclass
class Geometry:
    """Consecutive targets and their meshes as one geometry source for the kernels."""
    targets: list
    source: MeshPieces

    def slices(self):
        """(target, first, last + 1) of each target's written values (``MeshPieces.outputs``)."""
        offsets = self.source.output_offsets
        return zip(self.targets, offsets, offsets[1:])

    def element_slices(self):
        """(target, first, last + 1) of each target's elements."""
        offsets = self.source.offsets
        return zip(self.targets, offsets, offsets[1:])


def checked_kernel(method, table_size, rounding, dtype=np.float32):
    try:
        return build_kernel(method, table_size, rounding, dtype)
    except InputError as error:
        raise BakeError.of(error) from None


def plan_bake(view, settings, meshes, warnings, world=None, attribute_names=None, light_names=None, emits=False):
    """Every check of a bake on the render's ``view`` of the scene, before anything is read
    or written: a BakePlan or a BakeError.  ``meshes`` (``bake_candidates``) are checked;
    ``world`` is the scene's (``scene_world``) when the bake lights with it;
    ``attribute_names`` are the color attributes the operation will write (default: the
    settings' one), each checked on every mesh.  ``light_names`` keeps only those lights;
    ``emits``: whether a caster's material emits light."""
    lights = []
    if settings.bake_type == 'LIGHTING':
        lights = scene_lights(view, light_names, warnings)
        if not lights and world is None and not emits:
            why = in_parentheses(warning for warning in warnings if warning.startswith("Light '"))
            raise BakeError("No lights{why}: add a light that is enabled for renders, in a collection enabled for "
                            "renders and not excluded from the view layer, or give the scene a world "
                            "(with the World option on)", why=why)
        if world is not None and not np.any(world.rgb):
            if not lights and not emits:
                warnings.append(Message("World '{name}' gives no light and there are no lights: the bake is black",
                                        name=world.name))
            world = None
    names = attribute_names or [settings.attribute_name]
    targets = [_check(obj, view, settings, names, warnings) for obj in meshes]
    # A mesh without vertices gets nothing written, not even an empty attribute.
    return BakePlan([target for target in targets if target.size], lights, warnings, world,
                    settings.bake_type == 'LIGHTING' and (emits or settings.bounces_light))


def read_scene(context, settings, meshes, warnings, attribute_names=None, light_names=None, rays=None,
               batched=True):
    """The bake's one read of the scene, as a render sees it: (plan, batches), a BakePlan
    of ``meshes`` (``bake_candidates``, with their ``warnings``) and a Geometry per batch of
    about BATCH_ELEMENTS (one batch unless ``batched``), and the ray engines the bake needs
    made in ``rays`` (an ``Engines`` or ``KeptVisibility``)."""
    plan, batches, start_directions = read_scene_parts(context, settings, meshes, warnings, attribute_names,
                                                        light_names, rays, batched)
    finished(start_directions())
    return plan, batches


def read_scene_parts(context, settings, meshes, warnings, attribute_names=None, light_names=None, rays=None,
                     batched=True):
    """``read_scene`` in parts: (plan, batches, a function giving the steps that find the
    directions the batches' rays start off along), those steps (for a big mesh, as long as
    the reading) coming after it."""
    world = scene_world(context.scene, warnings) if settings.bake_type == 'LIGHTING' and settings.world else None

    def reader(view):
        emits = settings.bake_type == 'LIGHTING' and emitting(view)
        plan = plan_bake(view, settings, meshes, warnings, world, attribute_names, light_names, emits)
        groups = list(_batches(plan.targets)) if batched else [plan.targets]
        batches = read_geometry_batches(groups, settings.domain)
        # Read while the render's meshes exist; the directions are found from it afterwards.
        topologies = [_missing_topologies(geometry) for geometry in batches] \
            if settings.casts_rays or plan.surfaces_light else []
        if rays is not None and batches:
            rays.prepare(view, [geometry.source for geometry in batches],
                         needed_blockers(settings, plan.lights, plan.world, plan.surfaces_light), warnings,
                         plan.surfaces_light)
        return plan, batches, lambda: (step for missing in topologies for step in start_direction_steps(*missing))
    return read_as_rendered(context, reader)


def bake(context, settings, objects=None, light_names=None, kept=None, bases=None):
    """Bake ``objects`` (default: the selected objects) and return a BakeResult.

    What rays give (shadows, the world's light) comes from ``kept`` when given (live relighting keeps it: ``rays.visibility.KeptVisibility``),
    else is cast for the bake.  ``bases`` (a dict, live relighting's) keeps the values each
    attribute had before its first bake, for the blend modes to start from every time.
    Raises BakeError, having changed nothing, when the input is bad.
    """
    return finished(bake_steps(context, settings, objects, light_names, kept, bases))


def bake_steps(context, settings, objects=None, light_names=None, kept=None, bases=None, short_steps=False):
    """``bake`` as steps (a ``Job``'s): yields ``(what, fraction of the bake done)`` as it
    goes, and writes everything in its last step, after the last yield: a bake closed before
    it ends has written nothing, and the ray engines it made are removed.  ``short_steps``
    where someone may cancel: no step much over half a second on a big mesh, for about a
    tenth more time (``RayEngine``)."""
    start = time.perf_counter()
    settings.check()
    kernel = checked_kernel(settings.method, settings.table_size, settings.rounding)
    warnings = []
    meshes = bake_candidates(context, objects, warnings)
    yield "Reading the scene", 0.0
    with ExitStack() as stack:
        rays = kept if kept is not None else stack.enter_context(Engines(short_steps))
        plan, batches, start_directions = read_scene_parts(context, settings, meshes, warnings,
                                                           light_names=light_names, rays=rays)
        for _ in start_directions():
            yield "Finding where rays start", READ / 3
        engines = kept.engines if kept is not None else rays
        for _ in engines.tree_steps():
            yield "Building the ray tree", 2 * READ / 3
        result = BakeResult(lights=len(plan.lights), warnings=plan.warnings,
                            world=plan.world.name if plan.world else None)
        if settings.bake_type == 'AO':
            colors = yield from _occlusion_colors(context, settings, batches, engines)
        else:
            colors = yield from _lighting_colors(settings, plan_shader(settings, plan, kernel), plan, batches, kept,
                                                 engines)
        yield "Shading", SHADING
        colors, divisor = _first_pass(colors, settings, batches)
    yield "Writing", WRITING
    if settings.normalize:
        result.normalization = 1.0 / divisor
    for geometry, rgba in zip(batches, colors):
        result.clamped += write(geometry, rgba(), settings, settings.attribute_name, divisor, bases)
        result.objects += [target.obj.name for target in geometry.targets]
        result.elements += geometry.source.output_size
        result.largest_batch = max(result.largest_batch, geometry.source.output_size)
    evaluate_own_writes(context)
    if result.clamped:
        result.warnings.append(Message("Byte colors stop at 1: {share:.1%} of the elements were brighter and are "
                                       "clamped; turn on Normalize, or lower the Intensity",
                                       share=result.clamped / result.elements))
    result.milliseconds = (time.perf_counter() - start) * 1000.0
    return result


def _first_pass(colors, settings, batches):
    """(colors, Normalize's divisor).  Several batches are each shaded once before the first
    is written, so that a value float32 cannot hold stops the bake before any write, and
    Normalize takes their largest magnitude on the way; one batch that Normalize needs first
    is shaded once and kept."""
    if len(colors) <= 1:
        if not (colors and settings.normalize):
            return colors, 1.0
        rgba = colors[0]()
        return [lambda out=None: rgba], _divisor([largest_magnitude(rgba, settings.channel)])
    scratch = np.empty((max(geometry.source.output_size for geometry in batches), 4), np.float32)
    peaks = []
    for geometry, rgba in zip(batches, colors):
        shaded = rgba(scratch[:geometry.source.output_size])
        if settings.normalize:
            peaks.append(largest_magnitude(shaded, settings.channel))
    return colors, _divisor(peaks) if settings.normalize else 1.0


def _divisor(peaks):
    """Normalize's divisor: the largest magnitude, or 1 when nothing is lit."""
    return max(peaks) or 1.0


def plan_shader(settings, plan, kernel):
    """The Shader of ``kernel`` for the plan's lights, with the settings' intensity, ambient and threads."""
    return Shader(kernel, plan.lights, settings.intensity, settings.ambient, threads=settings.threads)


def _lighting_colors(settings, shader, plan, batches, kept, engines):
    """As steps, per batch, a function that shades it (into ``out`` when given); its rays are cast now."""
    terms = yield from scaled(cast_light_steps(settings, plan, batches, shader, engines, kept), READ, SHADING)
    return [lambda out=None, geometry=geometry, visible=visible: shaded_outputs(
        geometry, out, lambda into: shade(shader, geometry, into, factors=visible.factors, world=visible.world))
        for geometry, visible in zip(batches, terms)]


def shaded_outputs(geometry, out, shaded):
    """The values written for ``geometry`` (into ``out`` when given) from ``shaded(into)``, its
    elements' rows (into ``into`` when not None): corner groups' means at their vertices."""
    if not geometry.source.grouped:
        return shaded(out)
    return geometry.source.outputs(shaded(None), out)


def cast_light_steps(settings, plan, batches, shader, engines, kept=None):
    """The light stage, as steps yielding ``(what, fraction of its rays done)``: a
    ``Visibility`` per batch (each light's fractions, the world's light), cast by ``engines``
    or taken from ``kept`` (live relighting's ``KeptVisibility``), for the lights as
    ``shader`` prepares them.  Where the world's light at the elements comes from the rays
    that gather the bounces (``shares_world_rays``), it comes with the casters' surfaces'."""
    sources = [geometry.source for geometry in batches]
    lights = shader.prepared(sources[0].frame) if sources else []
    world = None if shares_world_rays(settings, plan.world, engines) else plan.world
    direct = (kept.terms_steps(settings, lights, world, sources) if kept
              else visibility_steps(settings, lights, world, sources, engines))
    terms = yield from scaled(direct, 0.0, 0.5 if plan.surfaces_light else 1.0)
    surfaces = (yield from scaled(surface_light_steps(settings, sources, lights, plan.lights, plan.world, engines,
                                                      plan.warnings, kept), 0.5, 1.0)) if sources else None
    for visible, light in zip(terms, surfaces or ()):   # it shades as the world does, and is not linked
        visible.world = light_term(light) if visible.world is None else visible.world.plus(light)
    return _received(terms, batches, lights)


def scaled(steps, low, high):
    """Steps of ``(what, fraction)`` passed on with the fraction mapped into [low, high]."""
    return passed_on(steps, lambda step: (step[0], low + (high - low) * step[1]))


def _received(visibilities, batches, lights):
    """The visibilities with light linking: each light's fractions are 0 on the elements of
    the objects its receivers leave out."""
    for geometry, visible in zip(batches, visibilities):
        for index, light in enumerate(lights):
            if light.receivers is None:
                continue
            lit = np.ones(geometry.source.size, FACTOR_DTYPE)
            for target, start, stop in geometry.element_slices():
                if not light.receivers.links(target.obj.name_full):
                    lit[start:stop] = 0.0
            factors = visible.factors[index]
            visible.factors[index] = lit if factors is None else factors * lit
    return visibilities


def _occlusion_colors(context, settings, batches, engines):
    """As steps, per batch, a function that gives its ambient occlusion as grey RGBA rows; its
    rays are cast now."""
    distance = settings.occlusion_distance(context.scene)
    values = yield from scaled(occlusion_steps(settings, [geometry.source for geometry in batches], distance,
                                                engines), READ, SHADING)
    return [lambda out=None, value=value, geometry=geometry: grey(geometry.source.outputs(value), out)
            for value, geometry in zip(values, batches)]


def grey(values, out=None):
    """RGBA rows (N, 4) float32 (``out`` when given) with ``values`` in red, green and blue, and alpha 1."""
    rgba = np.empty((len(values), 4), np.float32) if out is None else out
    rgba[:, :3] = values[:, None]
    rgba[:, 3] = 1.0
    return rgba


def evaluate_own_writes(context):
    """Let Blender take in this operation's writes now, telling the cache they are its own
    (Blender would evaluate them at the next redraw or bake anyway)."""
    with CHANGES.own_updates():
        context.evaluated_depsgraph_get()


def shade(shader, geometry, out=None, source=None, factors=None, soft_values=None, world=None):
    """``shader.shade`` of the geometry (or of ``source``, the same elements in another
    form), with a value float32 cannot hold reported as a BakeError naming object and light."""
    try:
        return shader.shade(source or geometry.source, out, factors, soft_values, world)
    except NotRepresentable as error:
        piece = geometry.source.element_piece(error.element) if error.element is not None else None
        if piece is None:
            raise BakeError.of(error) from None
        raise BakeError("Object '{name}': {problem}", name=geometry.targets[piece].obj.name,
                        problem=Message.of(error)) from None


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


def read_geometry_batches(batches, domain):
    """A Geometry per batch of targets, all in one frame (shadows are cast in it)."""
    pieces = [read_pieces(targets, domain) for targets in batches]
    frame = pieces_frame([piece for batch in pieces for piece in batch])
    return [Geometry(targets, MeshPieces(batch, frame)) for targets, batch in zip(batches, pieces)]


def read_pieces(targets, domain):
    """The targets' MeshPieces, read from Blender once and then kept (see geometry_cache);
    a BakeError for a mesh whose world-space vertices float32 cannot hold."""
    pieces = []
    for target in targets:
        piece = CACHE.piece(target.obj, target.evaluated_object, target.evaluated_mesh, domain)
        if piece.size:
            bounds = np.abs(piece.world_bounds())
            if not np.all(np.isfinite(bounds)):
                raise BakeError("Object '{name}': its vertices or transform are not finite", name=target.obj.name)
            if bounds.max() > MAGNITUDE_LIMIT:
                raise BakeError("Object '{name}': its vertices reach {reach:.3g} in world space, beyond {limit:g}",
                                name=target.obj.name, reach=bounds.max(), limit=MAX_MAGNITUDE)
        pieces.append(piece)
    return pieces


def _missing_topologies(geometry):
    """(pieces, their topologies): the pieces whose start directions are not found yet (they
    are kept with the piece), for ``start_direction_steps``."""
    missing = [(target, piece) for target, piece in zip(geometry.targets, geometry.source.pieces)
               if piece.start_directions is None and piece.size]
    return [piece for _, piece in missing], [read_topology(target.evaluated_mesh, piece) for target, piece in missing]


def write(geometry, rgba, settings, name, divisor=1.0, bases=None):
    """Write the bake's RGBA rows (one per element of ``geometry``), over ``divisor``, into
    attribute ``name`` of each mesh, blended; returns how many elements a Byte attribute
    clamped.  ``bases``: see ``bake``."""
    clamped = 0
    for target, start, stop in geometry.slices():
        mesh, overwrites = target.obj.data, target.overwrites[name]
        out, clipped = blend(rgba[start:stop], _base(bases, mesh, name, overwrites, settings.domain, stop - start),
                             settings, divisor)
        clamped += clipped
        write_colors(mesh, name, settings.domain, settings.color_type, out, overwrites)
    return clamped


def blend(rgba, existing, settings, divisor=1.0):
    """The blend stage: the bake's rows over ``divisor`` with the ``existing`` values (or None),
    in the settings' blend mode and channel; (rows, how many a Byte attribute clamps)."""
    out = combined(rgba, existing, settings.blend_mode, settings.channel, divisor)
    return out, clamped_rows(out, settings.channel) if settings.color_type == 'BYTE_COLOR' else 0


def _base(bases, mesh, name, overwrites, domain, count):
    """The values the bake blends with: the attribute's now, or those kept in ``bases``
    (read again when the mesh no longer has ``count`` elements: it was edited meanwhile)."""
    if bases is None:
        return existing_colors(mesh, name, overwrites)
    key = (mesh.session_uid, name, domain)   # by identity: a renamed mesh keeps what it started from
    if key not in bases or (bases[key] is not None and len(bases[key]) != count):
        bases[key] = existing_colors(mesh, name, overwrites)
    return bases[key]


def kind_with_article(object_type):
    """'a camera', 'an empty', 'an armature': an object type for a sentence."""
    kind = object_type.lower().replace('_', ' ')
    return f"{'an' if kind[0] in 'aeiou' else 'a'} {kind}"


# kind_with_article's words for the object types a selection holds, to translate with their article.
OBJECT_KINDS = {'CAMERA': Message("a camera"), 'LIGHT': Message("a light"), 'EMPTY': Message("an empty"),
                'CURVE': Message("a curve"), 'SURFACE': Message("a surface"), 'FONT': Message("a font"),
                'META': Message("a meta"), 'CURVES': Message("a curves"), 'POINTCLOUD': Message("a pointcloud"),
                'VOLUME': Message("a volume"), 'GREASEPENCIL': Message("a greasepencil"),
                'GPENCIL': Message("a gpencil"),   # Blender 4.2's older Grease Pencil
                'ARMATURE': Message("an armature"), 'LATTICE': Message("a lattice"),
                'LIGHT_PROBE': Message("a light probe"), 'SPEAKER': Message("a speaker")}


def in_parentheses(messages):
    """' (first) (second)': each message in parentheses after a space, each translated when reported."""
    return reduce(lambda before, message: Message("{before} ({message})", before=before, message=message),
                  messages, "")


def bake_candidates(context, objects, warnings):
    """The mesh objects to bake (``objects``, default the selected ones), one per mesh, with
    warnings for what is skipped."""
    candidates = list(context.selected_objects if objects is None else objects)
    layer = context.view_layer
    layer.update()   # an object a script linked just now is in the layer only once it is updated
    members = set(layer.objects)
    outside = next((obj for obj in candidates if obj not in members), None)
    if outside is not None:
        raise BakeError("Object '{name}' is not in the view layer '{layer}' of the scene '{scene}' (its collection "
                        "is excluded, or it is in another scene): a bake lights what a render of that view layer "
                        "shows", name=outside.name, layer=layer.name, scene=context.scene.name)
    meshes, owners = [], {}
    for obj in sorted(candidates, key=lambda o: (o != context.active_object, o.name)):
        if obj.type != 'MESH':
            warnings.append(Message("Skipped '{name}': it is {kind}, not a mesh", name=obj.name,
                                    kind=OBJECT_KINDS.get(obj.type) or kind_with_article(obj.type)))
        elif not obj.data.is_editable:
            warnings.append(Message("Skipped '{name}': its mesh '{mesh}' is linked from a library or otherwise not "
                                    "editable; make it local to bake it", name=obj.name, mesh=obj.data.name))
        elif obj.data.name_full in owners:
            warnings.append(Message("Skipped '{name}': it shares its mesh with '{owner}', which was baked",
                                    name=obj.name, owner=owners[obj.data.name_full]))
        else:
            owners[obj.data.name_full] = obj.name
            meshes.append(obj)
    if not meshes:
        skipped = in_parentheses(warning for warning in warnings if warning.startswith("Skipped"))
        if objects is None:
            raise BakeError("No mesh selected{skipped}: select the mesh objects to bake", skipped=skipped)
        raise BakeError("No meshes to bake in the view layer '{layer}'{skipped}", layer=layer.name, skipped=skipped)
    return meshes


def _check(obj, view, settings, attribute_names, warnings):
    mesh = obj.data
    if obj.mode == 'EDIT':
        # Its mesh is being edited: what is written now, leaving Edit Mode overwrites.
        raise BakeError("Object '{name}' is in Edit Mode (a file saved in Edit Mode opens in it): switch it to "
                        "Object Mode to bake it", name=obj.name)
    if obj.mode == 'SCULPT' and obj.use_dynamic_topology_sculpting:
        # Its mesh lives in the sculpt's own copy, which leaving the mode writes back over it.
        raise BakeError("Object '{name}' is in Sculpt Mode with Dynamic Topology (a file saved so opens in it): "
                        "switch it to Object Mode to bake it", name=obj.name)
    evaluated_object, evaluated_data, shape = evaluated_mesh(obj, view.depsgraph, settings.topology_modifiers,
                                                             warnings)
    if not evaluated_object.is_evaluated:
        warnings.append(Message("Object '{name}' is disabled for renders: it is baked without its modifiers, and "
                                "casts no shadow", name=obj.name))
    overwrites = {name: check_target(obj, name, settings.domain, settings.color_type, settings.overwrite)
               for name in attribute_names}
    size = shape[0] if settings.domain == 'POINT' else shape[3]
    return Target(obj, view.placed_object(obj, evaluated_object), evaluated_data, size, overwrites)
