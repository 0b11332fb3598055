# SPDX-License-Identifier: GPL-3.0-or-later
"""Workbench renders of color attributes, leaving the scene as it was found.
See docs/design.md."""

from contextlib import contextmanager
import bpy
from mathutils import Vector

RESOLUTION = (960, 540)
FRAME_MARGIN = 0.05  # of the image, on each side, around framed objects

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
def framed_camera(scene, objects, direction=(1.0, -1.6, 1.0)):
    """A temporary scene camera framed on ``objects``, looking back along ``direction``; the
    scene's own camera comes back after."""
    previous = scene.camera
    data = bpy.data.cameras.new("LambertBake Framing")
    camera = bpy.data.objects.new("LambertBake Framing", data)
    scene.collection.objects.link(camera)
    try:
        _frame(camera, objects, Vector(direction).normalized())
        scene.camera = camera
        yield camera
    finally:
        scene.camera = previous
        bpy.data.objects.remove(camera)
        bpy.data.cameras.remove(data)


def _frame(camera, objects, direction):
    """Look along -``direction`` at the objects' bounding boxes, fitted to the image at the
    scene's resolution less a margin on each side, by Blender's own ``camera_fit_coords``."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    camera.rotation_euler = (-direction).to_track_quat('-Z', 'Y').to_euler()
    lens = camera.data.lens
    # A longer lens fits the corners into the middle (1 - 2 margin) of the frame.
    camera.data.lens = lens / (1.0 - 2.0 * FRAME_MARGIN)
    location, _ = camera.camera_fit_coords(bpy.context.evaluated_depsgraph_get(),
                                           [value for corner in corners for value in corner])
    camera.data.lens = lens
    camera.location = location
    depths = [(corner - location).dot(-direction) for corner in corners]
    camera.data.clip_start = max(min(depths) * 0.5, max(depths) * 1e-4)
    camera.data.clip_end = max(depths) * 1.5
    bpy.context.view_layer.update()


def render_to(scene, filepath):
    """Render the scene from its camera and write the image to ``filepath``."""
    scene.render.filepath = str(filepath)
    bpy.ops.render.render(write_still=True)
