# SPDX-License-Identifier: GPL-3.0-or-later
"""Workbench renders of color attributes, leaving the scene as it was found.

A render shows each mesh's active color attribute with flat lighting and the Standard
view transform, so that a pixel is the attribute's color and nothing else.
"""

from contextlib import contextmanager
import math

import bpy
from mathutils import Vector

RESOLUTION = (960, 540)

# (path from the scene, value) for an attribute render; every path is restored afterwards.
_ATTRIBUTE_RENDER = (
    ('render.engine', 'BLENDER_WORKBENCH'),
    ('display.shading.light', 'FLAT'),
    ('display.shading.color_type', 'VERTEX'),
    ('view_settings.view_transform', 'Standard'),
    ('view_settings.look', 'None'),
    ('view_settings.exposure', 0.0),
    ('view_settings.gamma', 1.0),
    ('render.resolution_percentage', 100),
    ('render.film_transparent', False),
    # Dithering would add noise to the 8-bit colors: the masks must see the attributes only.
    ('render.dither_intensity', 0.0),
    ('render.image_settings.file_format', 'PNG'),
    ('render.image_settings.color_mode', 'RGB'),
    ('render.image_settings.color_depth', '8'),
)
_RESTORED = _ATTRIBUTE_RENDER + (('render.resolution_x', None), ('render.resolution_y', None),
                                 ('display.render_aa', None), ('render.filepath', None), ('camera', None))


def _owner(scene, path):
    *parents, name = path.split('.')
    owner = scene
    for parent in parents:
        owner = getattr(owner, parent)
    return owner, name


def setup_attribute_render(scene, resolution=RESOLUTION, anti_aliasing='8'):
    """Set the scene to render its meshes' active color attributes exactly."""
    for path, value in _ATTRIBUTE_RENDER:
        owner, name = _owner(scene, path)
        setattr(owner, name, value)
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.display.render_aa = anti_aliasing


@contextmanager
def preserved_render_settings(scene):
    """Restore every render setting an attribute render touches, and the scene camera."""
    saved = [(path, getattr(*_owner(scene, path))) for path, _ in _RESTORED]
    try:
        yield
    finally:
        for path, value in saved:
            owner, name = _owner(scene, path)
            setattr(owner, name, value)


@contextmanager
def scene_camera(scene, objects):
    """The scene camera, or a temporary one framed on ``objects`` that is removed afterwards."""
    if scene.camera is not None:
        yield scene.camera
        return
    with framed_camera(scene, objects) as camera:
        yield camera


@contextmanager
def framed_camera(scene, objects, direction=(1.0, -1.6, 1.0), wide=False):
    """A temporary scene camera framed on ``objects``, looking back along ``direction``; the
    scene's own camera comes back after.  ``wide`` fits their bounding sphere to the image's
    width rather than its height (a row of objects seen from the front)."""
    previous = scene.camera
    data = bpy.data.cameras.new("LambertBake Framing")
    camera = bpy.data.objects.new("LambertBake Framing", data)
    scene.collection.objects.link(camera)
    try:
        _frame(camera, objects, Vector(direction).normalized(), wide)
        scene.camera = camera
        yield camera
    finally:
        scene.camera = previous
        bpy.data.objects.remove(camera)
        bpy.data.cameras.remove(data)


def _frame(camera, objects, direction, wide):
    """Look at the objects' bounding sphere from ``direction``, filling the view."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    low = Vector(tuple(min(c[i] for c in corners) for i in range(3)))
    high = Vector(tuple(max(c[i] for c in corners) for i in range(3)))
    centre, radius = (low + high) / 2.0, max((high - low).length / 2.0, 1e-3)
    # The lens angle spans the image's longer side; fit the sphere in the shorter one unless wide.
    half_angle = camera.data.angle / 2.0 if wide else \
        math.atan(math.tan(camera.data.angle / 2.0) * min(RESOLUTION) / max(RESOLUTION))
    distance = radius / math.sin(half_angle)
    camera.location = centre + direction * distance
    camera.rotation_euler = (-direction).to_track_quat('-Z', 'Y').to_euler()
    camera.data.clip_start = max(distance - radius * 2.0, distance * 1e-3)
    camera.data.clip_end = distance + radius * 2.0
    bpy.context.view_layer.update()


def render_to(scene, filepath):
    """Render the scene from its camera and write the image to ``filepath``."""
    scene.render.filepath = str(filepath)
    bpy.ops.render.render(write_still=True)
