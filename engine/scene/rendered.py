# SPDX-License-Identifier: GPL-3.0-or-later
"""The scene as a render sees it: what every bake reads (``read_as_rendered``), and the
engine's temporary datablocks.  See docs/design.md."""

from contextlib import contextmanager
from dataclasses import dataclass, field

import bpy
import numpy as np

from ..errors import BakeError

PREFIX = ".LambertBake Render"
TAG = "lambert_bake_temporary"


@dataclass
class SceneView:
    """What a reader gets: the render's depsgraph, and the user's own scene and view layer.
    ``simulated``: the rigid bodies as the viewport simulated them (session_uid -> evaluated
    object), where the depsgraph is a copy's, which has no simulation cache."""
    depsgraph: object
    scene: object
    view_layer: object
    simulated: dict = field(default_factory=dict)

    def placed(self, instance):
        """The world matrix (4, 4) float64 of a depsgraph instance, a rigid body's as simulated."""
        simulated = None if instance.is_instance else self.simulated.get(instance.object.original.session_uid)
        return np.array((simulated or instance).matrix_world, np.float64)

    def placed_object(self, obj, evaluated):
        """The evaluated object whose matrix places ``obj``: ``evaluated``, or the simulated rigid body."""
        return self.simulated.get(obj.session_uid, evaluated)


class _Reader(bpy.types.RenderEngine):
    bl_idname = 'LAMBERT_BAKE_SCENE_READER'
    bl_label = "Lambert Bake scene reader"
    bl_use_postprocess = False   # no compositing, no sequencer
    request = None               # the read under way: (view layer name, scene, view layer, reader, outcome)

    def render(self, depsgraph):
        name, scene, view_layer, simulated, reader, outcome = _Reader.request
        if depsgraph.view_layer.name != name or 'value' in outcome or 'error' in outcome:
            return
        try:
            outcome['value'] = reader(SceneView(depsgraph, scene, view_layer, simulated))
        except BaseException as error:   # Blender would print it and go on: the bake raises it
            outcome['error'] = error


def read_as_rendered(context, reader):
    """``reader(view)`` (a SceneView) run on the render's evaluation of the context's scene
    and view layer; returns what it returns, or raises what it raises."""
    scene, view_layer = context.scene, context.view_layer
    depsgraph = context.evaluated_depsgraph_get()   # every cache hears of the edits since the last evaluation first
    if render_difference(scene, view_layer) is None:
        return reader(SceneView(depsgraph, scene, view_layer))
    outcome = {}
    bpy.utils.register_class(_Reader)
    try:
        with temporaries() as keep:
            copy = keep(scene.copy())
            copy.name = PREFIX
            copy.render.engine = _Reader.bl_idname
            copy.render.resolution_x = copy.render.resolution_y = 4
            copy.render.resolution_percentage = 100
            for layer in copy.view_layers:
                layer.use = layer.name == view_layer.name
            if copy.camera is None:   # a render needs one; it sees nothing of it
                copy.camera = keep(bpy.data.objects.new(PREFIX, keep(bpy.data.cameras.new(PREFIX))))
            _Reader.request = (view_layer.name, scene, view_layer, _simulated(scene, depsgraph), reader, outcome)
            render_temporary(copy, copy.view_layers[view_layer.name])
    finally:
        _Reader.request = None
        bpy.utils.unregister_class(_Reader)
    if 'error' in outcome:
        raise outcome['error']
    if 'value' not in outcome:
        raise BakeError("View layer '{name}' could not be read as a render reads it", name=view_layer.name)
    return outcome['value']


def _simulated(scene, depsgraph):
    """The scene's rigid bodies as the viewport's ``depsgraph`` simulated them: a copy of the
    scene gets a rigid body world of its own, without the simulation's cache."""
    world = scene.rigidbody_world
    if world is None or not world.enabled or world.collection is None:
        return {}
    return {obj.session_uid: obj.evaluated_get(depsgraph) for obj in world.collection.all_objects}


def render_temporary(scene, view_layer=None, write_still=False):
    """Render one of this package's temporary scenes (it is the context's meanwhile, so
    that the user's scene sees no frame change, and its last render stays)."""
    if bpy.app.is_job_running('RENDER'):
        raise BakeError("A render is running: bake once it has finished")
    with bpy.context.temp_override(scene=scene, view_layer=view_layer or scene.view_layers[0]):
        bpy.ops.render.render(write_still=write_still)


@contextmanager
def temporaries():
    """Yields ``keep(datablock)``, which marks a datablock as this package's temporary; all
    are removed at the end, with a Render Result image that was not there before."""
    made = []
    had_result = any(image.type == 'RENDER_RESULT' for image in bpy.data.images)
    try:
        yield lambda datablock: keep_temporary(made, datablock)
    finally:
        if not had_result:   # a render made one: it shows nothing of the user's
            made += [image for image in bpy.data.images if image.type == 'RENDER_RESULT']
        bpy.data.batch_remove([datablock for datablock in made if alive(datablock)])


# Pairs of (viewport, render) settings: where they differ, so do the evaluations.
_MODIFIER_LEVELS = {'SUBSURF': ('levels', 'render_levels'), 'MULTIRES': ('levels', 'render_levels'),
                    'SCREW': ('steps', 'render_steps'), 'OCEAN': ('viewport_resolution', 'resolution')}
_VIEWPORT_NODES = {'GeometryNodeIsViewport', 'GeometryNodeViewportTransform'}   # Geometry Nodes that read the viewport
_SIMPLIFIED = (('simplify_subdivision', 'simplify_subdivision_render'),
               ('simplify_child_particles', 'simplify_child_particles_render'))


def render_difference(scene, view_layer):
    """Why a render may evaluate the view layer otherwise than the viewport does (a phrase),
    or None: a modifier's or object's viewport and render switches, a Subdivision, Multires,
    Screw or Ocean level, adaptive subdivision, particles' display amounts, a curve's or
    metaball's render resolution that differs anywhere in the file, a hidden object or
    collection (the viewport skips it), an object in a mode of its own (Edit, Sculpt, paint),
    Simplify's viewport settings, a Geometry Nodes node that reads the viewport."""
    render = scene.render
    if render.use_simplify and (render.use_simplify_normals or render.simplify_volumes != 1.0
                                or any(getattr(render, a) != getattr(render, b) for a, b in _SIMPLIFIED)):
        return "Simplify"
    hidden = _hidden_layer_collection(view_layer.layer_collection)
    if hidden:
        return f"collection '{hidden}' is hidden in the viewport"
    for collection in bpy.data.collections:
        if collection.hide_viewport != collection.hide_render:
            return f"collection '{collection.name}' differs for renders"
    for obj in view_layer.objects:
        if obj.hide_get(view_layer=view_layer) or obj.mode != 'OBJECT':
            return f"object '{obj.name}' is hidden or in {obj.mode.title()} Mode"
    for obj in bpy.data.objects:
        reason = _object_difference(obj)
        if reason:
            return f"object '{obj.name}': {reason}"
    viewport = next((tree for tree in bpy.data.node_groups if tree.bl_idname == 'GeometryNodeTree'
                     and any(node.bl_idname in _VIEWPORT_NODES for node in tree.nodes)), None)
    return f"node group '{viewport.name}' reads the viewport" if viewport else None


def _hidden_layer_collection(layer_collection):
    if layer_collection.exclude:
        return None
    if layer_collection.hide_viewport:
        return layer_collection.name
    return next(filter(None, map(_hidden_layer_collection, layer_collection.children)), None)


def adaptive_subdivision(obj):
    """Whether Cycles dices ``obj`` at render time (adaptive subdivision: a Subdivision
    modifier's in Blender 5, the object's Cycles setting before)."""
    return any(getattr(modifier, 'use_adaptive_subdivision', False) for modifier in obj.modifiers) or \
        getattr(getattr(obj, 'cycles', None), 'use_adaptive_subdivision', False)


def _object_difference(obj):
    if obj.hide_viewport != obj.hide_render or obj.show_instancer_for_viewport != obj.show_instancer_for_render:
        return "its viewport and render switches differ"
    if adaptive_subdivision(obj):
        return "Cycles dices its adaptive subdivision at render time"
    for modifier in obj.modifiers:
        levels = _MODIFIER_LEVELS.get(modifier.type)
        if modifier.show_viewport != modifier.show_render or (
                levels and getattr(modifier, levels[0]) != getattr(modifier, levels[1])):
            return f"modifier '{modifier.name}' differs for renders"
    for system in getattr(obj, 'particle_systems', ()):
        particles = system.settings
        if (particles.display_percentage != 100 or particles.display_step != particles.render_step
                or (particles.child_type != 'NONE' and particles.child_percent != particles.rendered_child_count)
                or (particles.render_type in ('OBJECT', 'COLLECTION') and particles.display_method != 'RENDER')):
            return f"particles '{particles.name}' differ for renders"
    data = obj.data
    if obj.type in ('CURVE', 'FONT', 'SURFACE') and any(
            getattr(data, f'render_resolution_{axis}') not in (0, getattr(data, f'resolution_{axis}')) for axis in 'uv'):
        return "its render resolution differs"
    if obj.type == 'META' and data.render_resolution != data.resolution:
        return "its render resolution differs"
    return None


def is_temporary(scene):
    """Whether ``scene`` is one this package made (a reading, the ray engine's): its updates
    and frame changes are none of the user's."""
    return bool(scene.original.get(TAG))


def keep_temporary(made, datablock):
    """``datablock``, marked as this package's temporary (never saved) and added to ``made``."""
    datablock.is_runtime_data = True   # never saved
    datablock[TAG] = True
    made.append(datablock)
    return datablock


def alive(datablock):
    try:
        datablock.name
        return True
    except ReferenceError:
        return False
