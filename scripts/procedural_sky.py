# SPDX-License-Identifier: GPL-3.0-or-later
"""Worlds for the tests and the benchmark: a uniform one, and a procedural sky (an
equirectangular image with a horizon, a gradient and a small bright sun, made here: no
image file is shipped) as an Environment Texture."""

import bpy
import numpy as np


def sky_image(width=96, height=48, sun=20.0):
    """A sky (H, W, 3), bottom row first: bluer up, darker below the horizon, and a small
    bright sun at u 0.3, 40 degrees up, spread over a few pixels."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    up = np.clip(2.0 * v - 1.0, 0.0, 1.0)[:, None] * np.ones(width)
    pixels = np.stack([0.4 + 0.2 * (1.0 - up), 0.5 + 0.2 * (1.0 - up), 0.6 + 0.6 * up], axis=-1)
    pixels[v < 0.5] *= 0.3
    distance = np.hypot((u[None] - 0.3) * width, (v[:, None] - (0.5 + 40.0 / 180.0)) * height)
    pixels += (sun * np.exp(-distance ** 2))[..., None] * np.array([1.0, 0.9, 0.7])
    return pixels.astype(np.float32)


def node_world(scene):
    """A new world with its nodes (Blender 4.x draws a world without nodes from its colour)."""
    world = bpy.data.worlds.new("Sky")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    scene.world = world
    return world


def uniform_world(scene, color, strength=1.0):
    world = node_world(scene)
    background = world.node_tree.nodes['Background']
    background.inputs['Color'].default_value = (*color, 1.0)
    background.inputs['Strength'].default_value = strength
    return world


def image_world(scene, rotation=(0.3, 0.0, 1.2), strength=1.5, sun=20.0):
    """``sky_image`` as a float image, through a Mapping node that turns it."""
    world = node_world(scene)
    tree = world.node_tree
    pixels = sky_image(sun=sun)
    height, width = pixels.shape[:2]
    image = bpy.data.images.new("Sky", width, height, float_buffer=True)
    image.pixels.foreach_set(np.concatenate([pixels, np.ones((height, width, 1), np.float32)], axis=-1).ravel())
    texture = tree.nodes.new('ShaderNodeTexEnvironment')
    texture.image = image
    mapping = tree.nodes.new('ShaderNodeMapping')
    mapping.inputs['Rotation'].default_value = rotation
    coordinates = tree.nodes.new('ShaderNodeTexCoord')
    tree.links.new(coordinates.outputs['Generated'], mapping.inputs['Vector'])
    tree.links.new(mapping.outputs['Vector'], texture.inputs['Vector'])
    tree.links.new(texture.outputs['Color'], tree.nodes['Background'].inputs['Color'])
    tree.nodes['Background'].inputs['Strength'].default_value = strength
    return world
