# SPDX-License-Identifier: GPL-3.0-or-later
"""Camera framing for the comparison's renders, by Blender's own camera_fit_coords."""

import bpy
import numpy as np
import pytest

from helpers import add_sphere


@pytest.mark.parametrize('direction', [(1.0, -1.6, 1.0), (0.0, -1.0, 0.35), (0.2, 0.3, 0.94)])
def test_a_framed_camera_fits_the_objects_with_its_margin(scene, direction):
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector
    from lambert_bake.engine.compare.renders import FRAME_MARGIN, RESOLUTION, framed_camera
    small_scene = [add_sphere("Left", location=(-1.5, 0.0, 0.0)), add_sphere("Right", location=(1.5, 0.5, 0.3))]
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = RESOLUTION
    cameras = len(bpy.data.cameras)
    with framed_camera(scene, small_scene, direction) as camera:
        assert scene.camera == camera
        corners = [obj.matrix_world @ Vector(corner) for obj in small_scene for corner in obj.bound_box]
        projected = np.array([tuple(world_to_camera_view(scene, camera, corner)) for corner in corners])
        clip = camera.data.clip_start, camera.data.clip_end
    assert len(bpy.data.cameras) == cameras and scene.camera.name == "Camera"
    assert projected[:, :2].min() >= FRAME_MARGIN - 1e-4 and projected[:, :2].max() <= 1 - FRAME_MARGIN + 1e-4
    assert np.any(np.abs(projected[:, :2] - FRAME_MARGIN) < 1e-3)      # tight: one side touches the margin
    assert clip[0] < projected[:, 2].min() and projected[:, 2].max() < clip[1]   # every corner within the clip range
