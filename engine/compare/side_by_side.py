# SPDX-License-Identifier: GPL-3.0-or-later
"""Side by side: one copy of an object per compared method, in a row, with labels; solo.
See docs/design.md."""

import json
import math

import bpy
from mathutils import Matrix, Vector

from ..scene.objects import LAYOUT_TAG, is_layout
from .run import ATTRIBUTE_PREFIX

COLLECTION_NAME = "LambertBake Side by Side"
# Blender's default viewport lens, 50 mm, across a 36 mm sensor: a wider real field only adds margin.
FIELD_OF_VIEW = 2.0 * math.atan(18.0 / 50.0)
# Objects with a surface to stand in; lights, cameras and empties take no room.
SOLID_TYPES = {'MESH', 'CURVE', 'SURFACE', 'META', 'FONT', 'CURVES', 'POINTCLOUD', 'VOLUME', 'GREASEPENCIL', 'GPENCIL'}


def compared_attributes(mesh, results):
    """The mesh's compared color attributes: in the last comparison's order, then any others."""
    names = [name for name in mesh.color_attributes.keys() if name.startswith(ATTRIBUTE_PREFIX)]
    order = {result.attribute: number for number, result in enumerate(results)}
    return sorted(names, key=lambda name: (order.get(name, len(order)), name))


def _result(name, results):
    return next((result for result in results if result.attribute == name), None)


def method_label(name, results):
    """The method's name as the last comparison gave it, or the attribute's key."""
    result = _result(name, results)
    return result.label if result else name.removeprefix(ATTRIBUTE_PREFIX)


def label_text(name, results):
    result = _result(name, results)
    if result is None:
        return method_label(name, results)
    return f"{result.label}\neq. 6 {result.eq6_percent:.4f} %\n{result.mvl_per_s:.0f} M vertex-lights/s"


def viewports(context):
    """Every 3D viewport of every window, in a stable order."""
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                yield area.spaces.active


def show(mesh, name):
    """Make ``name`` the mesh's displayed (active and render) color attribute."""
    colors = mesh.color_attributes
    colors.active_color_name = name
    colors.default_color_name = name


def lay_out(context, obj):
    """Lay out the copies of ``obj`` and switch the viewports to attribute colors; returns
    how many methods were laid out."""
    settings = context.scene.lambert_bake
    names = compared_attributes(obj.data, settings.compare_results)
    view, region = _view(context)
    occupied = [other for other in context.view_layer.objects if other.visible_get() and other.type in SOLID_TYPES]
    fonts = set(bpy.data.fonts)
    collection = bpy.data.collections.new(COLLECTION_NAME)
    collection[LAYOUT_TAG] = True
    context.scene.collection.children.link(collection)
    settings.side_by_side = collection
    _add_copies(obj, names, settings.compare_results, collection, view, occupied)
    spaces = list(viewports(context))
    settings.layout_state = json.dumps({
        'shading': [[space.shading.type, space.shading.color_type] for space in spaces],
        'views': [_view_state(space.region_3d) for space in spaces],
        'fonts': [font.name for font in set(bpy.data.fonts) - fonts]})
    for space in spaces:
        space.shading.type = 'SOLID'
        space.shading.color_type = 'VERTEX'
    if region is not None:
        _frame_view(region, view, [obj] + list(collection.objects))
    return len(names)


def _view_state(region):
    """What framing changes in a viewport, to restore it: location, distance, rotation, perspective."""
    return [tuple(region.view_location), region.view_distance, tuple(region.view_rotation), region.view_perspective]


def _view(context):
    """The rotation (columns: right, up, towards the viewer) of the view the layout is made
    from: the 3D viewport it is called from (or the first one; its camera's when it looks
    through it), else the scene's camera, else the front view; and that viewport's region
    to frame, or None."""
    space = context.space_data if getattr(context.space_data, 'type', None) == 'VIEW_3D' else next(
        viewports(context), None)
    camera = context.scene.camera
    region = space.region_3d if space is not None else None
    if region is not None and (region.view_perspective != 'CAMERA' or camera is None):
        return region.view_rotation.to_matrix(), region
    if camera is not None:
        return camera.matrix_world.to_3x3().normalized(), region
    return Matrix(((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))), None


def _corners(objects):
    return [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]


def _add_copies(obj, names, results, collection, view, occupied):
    """Copies in a row along the view's right, beyond everything visible (``occupied``), a
    quarter of the object's width apart; a label under each, facing the view."""
    right, up = view.col[0].normalized(), view.col[1].normalized()
    corners = _corners([obj])
    along = [corner.dot(right) for corner in corners]
    width = max(max(along) - min(along), 1e-3)
    beyond = max(corner.dot(right) for corner in _corners(occupied) + corners)
    heights = [corner.dot(up) for corner in corners]
    centre = sum(corners, Vector()) / len(corners)
    for number, name in enumerate(names):
        offset = right * (beyond - min(along) + width * (0.25 + 1.25 * number))
        copy = obj.copy()
        copy.data = obj.data.copy()   # its own mesh, so that its active color is its own
        copy.name = copy.data.name = f"{obj.name} {name.removeprefix(ATTRIBUTE_PREFIX)}"
        copy.parent = None
        copy.animation_data_clear()   # nothing may move or reshape it in its place in the row
        copy.constraints.clear()
        if copy.data.shape_keys is not None:
            copy.data.shape_keys.animation_data_clear()
        copy.matrix_world = Matrix.Translation(offset) @ obj.matrix_world
        show(copy.data, name)
        copy.visible_shadow = False   # the layout casts no shadow, on the scene or on itself
        copy[LAYOUT_TAG] = copy.name
        collection.objects.link(copy)
        below = up * (min(heights) - centre.dot(up) - 0.08 * width)
        collection.objects.link(_label(f"{copy.name} label", label_text(name, results), 0.09 * width,
                                       centre + offset + below, view))


def _label(name, body, size, location, view):
    """A text object facing the view, centred on ``location`` and hanging below it."""
    text = bpy.data.curves.new(name, 'FONT')
    text.body = body
    text.size = size
    text.align_x, text.align_y = 'CENTER', 'TOP'
    label = bpy.data.objects.new(name, text)
    label.matrix_world = Matrix.Translation(location) @ view.to_4x4()
    label.visible_shadow = False
    label[LAYOUT_TAG] = label.name
    return label


def _frame_view(region, view, objects):
    """Point the viewport along ``view`` at the objects' bounding sphere, all of it in view (a
    viewport that looked through the camera now looks the camera's way, in perspective)."""
    corners = _corners(objects)
    centre = sum(corners, Vector()) / len(corners)
    radius = max((corner - centre).length for corner in corners)
    if region.view_perspective == 'CAMERA':
        region.view_perspective = 'PERSP'
    region.view_rotation = view.to_quaternion()
    region.view_location = centre
    region.view_distance = radius / math.sin(FIELD_OF_VIEW / 2.0) * 1.1


def remove(context):
    """Delete the layout's collection, copies, meshes, labels, curves and fonts, and restore
    the viewport shading; anything else in its collection is the user's and stays."""
    settings = context.scene.lambert_bake
    collection = settings.side_by_side
    # A layout made before copies were tagged: its copies and labels are those that cast no shadow.
    legacy = not collection.get(LAYOUT_TAG)
    for obj in list(collection.objects):
        if not (is_layout(obj) or (legacy and not obj.visible_shadow)):
            if len(obj.users_collection) == 1:   # it would belong nowhere: the scene keeps it
                context.scene.collection.objects.link(obj)
            continue
        data = obj.data
        bpy.data.objects.remove(obj)
        if data is not None and data.users == 0:
            (bpy.data.meshes if isinstance(data, bpy.types.Mesh) else bpy.data.curves).remove(data)
    for child in list(collection.children):   # a collection the user put in it goes to the scene's
        if child.name not in context.scene.collection.children:
            context.scene.collection.children.link(child)
    bpy.data.collections.remove(collection)
    settings.side_by_side = None
    state = json.loads(settings.layout_state or '{}')
    for name in state.get('fonts', ()):
        font = bpy.data.fonts.get(name)
        if font is not None and font.users == 0:
            bpy.data.fonts.remove(font)
    spaces = list(viewports(context))
    for space, (shading, color) in zip(spaces, state.get('shading', ())):
        space.shading.type = shading
        space.shading.color_type = color
    for space, (location, distance, rotation, perspective) in zip(spaces, state.get('views', ())):
        region = space.region_3d
        region.view_location, region.view_distance = location, distance
        region.view_rotation, region.view_perspective = rotation, perspective
    settings.layout_state = ""
