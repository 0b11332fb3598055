# SPDX-License-Identifier: GPL-3.0-or-later
"""The scene's world as the kernels' ``World``: what Cycles lights a bake with.

Read from the active World Output's Surface: a Background whose Color is a constant (a
uniform world) or an Environment Texture (equirectangular, through an optional Mapping
and Texture Coordinate Generated); its Strength a constant.  A world without nodes (Blender
4.x) is its colour.  Anything else is not read: a warning names the node, and the bake takes
the world's viewport colour instead, as Workbench and EEVEE's probes do without nodes.
"""

import bpy
from mathutils import Euler
import numpy as np

from ...kernels.geometry import MAGNITUDE_LIMIT, MAX_MAGNITUDE
from ...kernels.world import World
from .errors import BakeError
from .scene import uses_nodes

MISSING_IMAGE = (1.0, 0.0, 1.0)   # what Cycles shows for an image it cannot read


class _Unread(Exception):
    """The world uses a node or link this reader does not follow: the message says which."""


def scene_world(scene, warnings):
    """The scene's world (a ``World``), or None when it has none or it is black."""
    world = scene.world
    if world is None:
        return None
    try:
        light = _world_light(world)
    except _Unread as unread:
        warnings.append(f"World '{world.name}': {unread}, which Lambert Bake does not read; "
                        f"its viewport colour is baked instead")
        light = World(world.name, tuple(world.color), signature=('colour',))
    rgb = np.asarray(light.rgb, np.float64)
    if not np.all(np.isfinite(rgb)) or np.abs(rgb).max() > MAGNITUDE_LIMIT:
        raise BakeError(f"World '{world.name}': its colour times strength is not finite or is beyond "
                        f"{MAX_MAGNITUDE:g}")
    if not rgb.any():
        return None
    return light


def _world_light(world):
    if not uses_nodes(world):
        return World(world.name, tuple(world.color), signature=('colour',))
    surface = _active_output(world.node_tree).inputs['Surface']
    if not surface.is_linked:
        return World(world.name, (0.0, 0.0, 0.0))
    background = _linked_node(surface)
    if background.bl_idname != 'ShaderNodeBackground':
        raise _Unread(f"its Surface is a {background.name} node, not a Background")
    strength = _constant(background.inputs['Strength'], background)
    color = background.inputs['Color']
    if not color.is_linked:
        rgb = tuple(strength * value for value in color.default_value[:3])
        return World(world.name, rgb, signature=('uniform',))
    return _environment(world, _linked_node(color), strength)


def _active_output(tree):
    outputs = [node for node in tree.nodes if node.bl_idname == 'ShaderNodeOutputWorld'
               and node.target in ('ALL', 'CYCLES')]
    active = [node for node in outputs if node.is_active_output] or outputs
    if not active:
        raise _Unread("it has no World Output")
    return active[0]


def _linked_node(socket):
    link = socket.links[0]
    if link.is_muted or not link.is_valid:
        raise _Unread(f"its {socket.name} link is muted or invalid")
    return link.from_node


def _constant(socket, node):
    if socket.is_linked:
        raise _Unread(f"the {socket.name} of its {node.name} node comes from another node")
    return float(socket.default_value)


def _environment(world, texture, strength):
    if texture.bl_idname != 'ShaderNodeTexEnvironment' or texture.projection != 'EQUIRECTANGULAR':
        raise _Unread(f"its Background colour comes from a {texture.name} node, not an equirectangular "
                      f"Environment Texture")
    mapping, translation = _mapping(texture.inputs['Vector'])
    image = texture.image
    if image is None or 0 in tuple(image.size):   # no image, or its file cannot be read
        return World(world.name, tuple(strength * value for value in MISSING_IMAGE), signature=('missing',))
    pixels = image_pixels(image)
    signature = ('image', image.name_full, image.filepath, tuple(image.size), image.colorspace_settings.name,
                 mapping.tobytes(), tuple(translation))
    return World(world.name, (strength,) * 3, pixels, mapping, tuple(translation), signature)


def _mapping(vector):
    """The Environment Texture's vector as (linear (3, 3), translation (3,)) of the direction."""
    identity = (np.eye(3), np.zeros(3))
    if not vector.is_linked:
        return identity
    node = _linked_node(vector)
    if node.bl_idname == 'ShaderNodeTexCoord':
        return _generated(vector, identity)
    if node.bl_idname != 'ShaderNodeMapping':
        raise _Unread(f"its Environment Texture's vector comes from a {node.name} node")
    inputs = node.inputs
    if inputs['Vector'].is_linked:
        _generated(inputs['Vector'], identity)
    location, rotation, scale = (_constant_vector(inputs[name], node) for name in ('Location', 'Rotation', 'Scale'))
    turn = np.array(Euler(rotation, 'XYZ').to_matrix())
    if node.vector_type == 'TEXTURE':   # the inverse transform
        linear = np.diag(1.0 / scale) @ turn.T
        return linear, -linear @ location
    if node.vector_type == 'NORMAL':
        return turn @ np.diag(1.0 / scale), np.zeros(3)
    return turn @ np.diag(scale), location if node.vector_type == 'POINT' else np.zeros(3)


def _generated(socket, identity):
    """A Texture Coordinate's Generated output is the direction itself in a world."""
    link = socket.links[0]
    if link.from_node.bl_idname != 'ShaderNodeTexCoord' or link.from_socket.name != 'Generated':
        raise _Unread(f"its texture coordinates are {link.from_node.name}'s {link.from_socket.name}")
    return identity


def _constant_vector(socket, node):
    if socket.is_linked:
        raise _Unread(f"the {socket.name} of its {node.name} node comes from another node")
    return np.array(socket.default_value[:], np.float64)


def image_pixels(image):
    """An image's colours (H, W, 3) float32, linear, bottom row first, as Cycles reads them."""
    width, height = image.size
    pixels = np.empty(width * height * image.channels, np.float32)
    image.pixels.foreach_get(pixels)
    rgb = pixels.reshape(height, width, image.channels)[..., :3]
    if not image.is_float and image.colorspace_settings.name == 'sRGB':
        rgb = srgb_to_linear(rgb)
    return np.ascontiguousarray(rgb, np.float32)


def srgb_to_linear(values):
    values = np.asarray(values, np.float32)
    return np.where(values <= 0.04045, values / 12.92, ((values + 0.055) / 1.055) ** 2.4).astype(np.float32)

