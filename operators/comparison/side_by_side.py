# SPDX-License-Identifier: GPL-3.0-or-later
"""Side by side: one copy of an object per compared method, in a row, with labels; solo.

The layout lives in a collection of its own (``scene.lambert_bake.side_by_side``), which
survives saving the file; its copies and labels have Shadow ray visibility off, so they cast
no shadow in a bake or a Cycles render; removing it deletes everything it added and restores the
viewport shading it changed.
"""

import json
import math

import bpy
from mathutils import Matrix, Vector

from .run import ATTRIBUTE_PREFIX

COLLECTION_NAME = "LambertBake Side by Side"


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
    fonts = set(bpy.data.fonts)
    collection = bpy.data.collections.new(COLLECTION_NAME)
    context.scene.collection.children.link(collection)
    settings.side_by_side = collection
    _add_copies(obj, names, settings.compare_results, collection)
    settings.layout_state = json.dumps({
        'shading': [[space.shading.type, space.shading.color_type] for space in viewports(context)],
        'fonts': [font.name for font in set(bpy.data.fonts) - fonts]})
    for space in viewports(context):
        space.shading.type = 'SOLID'
        space.shading.color_type = 'VERTEX'
    return len(names)


def _add_copies(obj, names, results, collection):
    """Copies in a row along X, one object width and a quarter apart, labels in front, below."""
    corners = [obj.matrix_world @ Vector(corner) for corner in obj.bound_box]
    width = max(max(c.x for c in corners) - min(c.x for c in corners), 1e-3)
    front = min(c.y for c in corners)
    bottom = min(c.z for c in corners)
    for number, name in enumerate(names, 1):
        shift = Matrix.Translation((1.25 * width * number, 0.0, 0.0))
        copy = obj.copy()
        copy.data = obj.data.copy()   # its own mesh, so that its active color is its own
        copy.name = copy.data.name = f"{obj.name} {name.removeprefix(ATTRIBUTE_PREFIX)}"
        copy.parent = None
        copy.matrix_world = shift @ obj.matrix_world
        show(copy.data, name)
        copy.visible_shadow = False   # the layout casts no shadow, on the scene or on itself
        collection.objects.link(copy)
        text = bpy.data.curves.new(f"{copy.name} label", 'FONT')
        text.body = label_text(name, results)
        text.size = 0.09 * width
        text.align_x = 'CENTER'
        label = bpy.data.objects.new(text.name, text)
        centre_x = sum(c.x for c in corners) / len(corners) + 1.25 * width * number
        label.location = (centre_x, front - 0.05 * width, bottom - 0.05 * width)
        label.rotation_euler = (math.pi / 2, 0.0, 0.0)
        label.visible_shadow = False
        collection.objects.link(label)


def remove(context):
    """Delete the layout's collection, copies, meshes, labels, curves and fonts, and restore
    the viewport shading."""
    settings = context.scene.lambert_bake
    collection = settings.side_by_side
    for obj in list(collection.objects):
        data = obj.data
        bpy.data.objects.remove(obj)
        if data is not None and data.users == 0:
            (bpy.data.meshes if isinstance(data, bpy.types.Mesh) else bpy.data.curves).remove(data)
    bpy.data.collections.remove(collection)
    settings.side_by_side = None
    state = json.loads(settings.layout_state or '{}')
    for name in state.get('fonts', ()):
        font = bpy.data.fonts.get(name)
        if font is not None and font.users == 0:
            bpy.data.fonts.remove(font)
    for space, (shading, color) in zip(viewports(context), state.get('shading', ())):
        space.shading.type = shading
        space.shading.color_type = color
    settings.layout_state = ""
