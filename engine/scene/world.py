# SPDX-License-Identifier: GPL-3.0-or-later
"""The scene's world as the kernels' ``World``: what Cycles lights a bake with, read directly
where that is exact, else rendered by Cycles.  See docs/design.md."""

from dataclasses import dataclass
import math
import os
import tempfile

import bpy
from mathutils import Euler
import numpy as np

from ...kernels.geometry import MAGNITUDE_LIMIT, MAX_MAGNITUDE
from ...kernels.vectors import LUMINANCE
from ...kernels.world import World
from ..errors import BakeError, Message
from .rendered import render_temporary, temporaries
from .objects import uses_nodes

MISSING_IMAGE = (1.0, 0.0, 1.0)   # what Cycles shows for an image it cannot read


class Unread(Exception):
    """A world or material uses a node or setting that only a render reads exactly:
    ``reason``, a Message, says which."""

    def __init__(self, reason):
        super().__init__(reason)
        self.reason = reason


def scene_world(scene, warnings):
    """The scene's world (a ``World``; its ``rgb`` is 0 where it gives no light), or None
    when the scene has none."""
    world = scene.world
    if world is None:
        return None
    visibility = getattr(world, 'cycles_visibility', None)   # the Cycles add-on's: absent without it
    if visibility is not None and not visibility.diffuse:
        warnings.append(Message("World '{name}': its Diffuse ray visibility is off, so it gives no light, as in "
                                "Cycles", name=world.name))
        return World(world.name, (0.0, 0.0, 0.0))
    try:
        light = _world_light(world)
    except Unread as unread:
        light = rendered_world(scene, world, unread.reason, warnings)
    rgb = np.asarray(light.rgb, np.float64)
    if not np.all(np.isfinite(rgb)) or np.abs(rgb).max() > MAGNITUDE_LIMIT:
        raise BakeError("World '{name}': its colour times strength is not finite or is beyond {limit:g}",
                        name=world.name, limit=MAX_MAGNITUDE)
    return light


def _world_light(world):
    if not uses_nodes(world):
        return World(world.name, tuple(world.color), signature=('colour',))
    surface = _active_output(world.node_tree).inputs['Surface']
    if not surface.is_linked:
        return World(world.name, (0.0, 0.0, 0.0))
    background = linked_node(surface)
    if background.bl_idname != 'ShaderNodeBackground':
        raise Unread(Message("its Surface is a {node} node", node=background.name))
    strength = _constant(background.inputs['Strength'], background)
    color = background.inputs['Color']
    if not color.is_linked:
        rgb = tuple(strength * value for value in color.default_value[:3])
        return World(world.name, rgb, signature=('uniform',))
    return _environment(world, linked_node(color), strength)


def active_output(tree, kind, missing):
    """The output node of ``kind`` (its bl_idname) a Cycles render uses in ``tree``; ``missing``:
    the Message of the Unread raised where it has none."""
    outputs = [node for node in tree.nodes if node.bl_idname == kind and node.target in ('ALL', 'CYCLES')]
    active = [node for node in outputs if node.is_active_output] or outputs
    if not active:
        raise Unread(missing)
    return active[0]


def _active_output(tree):
    return active_output(tree, 'ShaderNodeOutputWorld', Message("it has no World Output"))


def linked_node(socket):
    """The node linked into ``socket`` (a linked one); a muted or invalid link is read only by a render."""
    link = socket.links[0]
    if link.is_muted or not link.is_valid or link.from_node.mute:
        raise Unread(Message("its {socket} link or node is muted or invalid", socket=socket.name))
    return link.from_node


def _constant(socket, node):
    if socket.is_linked:
        raise Unread(Message("the {socket} of its {node} node comes from another node", socket=socket.name,
                              node=node.name))
    return float(socket.default_value)


def _environment(world, texture, strength):
    if texture.bl_idname != 'ShaderNodeTexEnvironment' or texture.projection != 'EQUIRECTANGULAR' \
            or texture.interpolation != 'Linear':
        raise Unread(Message("its Background colour comes from a {node} node", node=texture.name))
    mapping, translation = _mapping(texture.inputs['Vector'])
    image = texture.image
    if image is None or (image.source in ('FILE', 'GENERATED') and 0 in tuple(image.size)):   # no image, or unreadable
        return World(world.name, tuple(strength * value for value in MISSING_IMAGE), signature=('missing',))
    pixels = image_pixels(image)
    signature = ('image', image.name_full, image.filepath, tuple(image.size), image.colorspace_settings.name,
                 mapping.tobytes(), tuple(translation))
    return World(world.name, (strength,) * 3, pixels, mapping, tuple(translation), signature)


def _mapping(vector):
    """The Environment Texture's vector as (linear (3, 3), translation (3,)) of the direction:
    a turn, and a uniform scale (which changes no direction); any other Mapping is for a
    render, whose sky is then drawn from as any image's is."""
    identity = (np.eye(3), np.zeros(3))
    if not vector.is_linked:
        return identity
    node = linked_node(vector)
    if node.bl_idname == 'ShaderNodeTexCoord':
        return _generated(vector, identity)
    if node.bl_idname != 'ShaderNodeMapping':
        raise Unread(Message("its Environment Texture's vector comes from a {node} node", node=node.name))
    inputs = node.inputs
    if inputs['Vector'].is_linked:
        _generated(inputs['Vector'], identity)
    rotation, scale = (_constant_vector(inputs[name], node) for name in ('Rotation', 'Scale'))
    moves = node.vector_type in ('POINT', 'TEXTURE') and np.any(_constant_vector(inputs['Location'], node))
    if moves or not (np.all(scale > 0.0) and np.ptp(scale) == 0.0):
        raise Unread(Message("its {node} node moves, stretches or flattens directions", node=node.name))
    turn = np.array(Euler(rotation, 'XYZ').to_matrix())
    return (turn.T if node.vector_type == 'TEXTURE' else turn), np.zeros(3)


def _generated(socket, identity):
    """A Texture Coordinate's Generated output is the direction itself in a world."""
    link = socket.links[0]
    if link.from_node.bl_idname != 'ShaderNodeTexCoord' or link.from_socket.name != 'Generated':
        raise Unread(Message("its texture coordinates are {node}'s {socket}", node=link.from_node.name,
                                      socket=link.from_socket.name))
    return identity


def _constant_vector(socket, node):
    if socket.is_linked:
        raise Unread(Message("the {socket} of its {node} node comes from another node", socket=socket.name,
                              node=node.name))
    return np.array(socket.default_value[:], np.float64)


def image_pixels(image):
    """A still image's colours (H, W, 3) float32, linear, bottom row first, as Cycles reads
    them: a pixel with a channel that is not finite is black.  Only images Blender holds in
    scene-linear, or sRGB, are read; any other is for a render."""
    if image.source not in ('FILE', 'GENERATED'):
        raise Unread(Message("its image '{image}' is a {source}", image=image.name, source=image.source.lower()))
    colorspace = image.colorspace_settings
    if not (image.is_float or colorspace.is_data or colorspace.name == 'sRGB'):
        raise Unread(Message("its image '{image}' is in {colorspace}", image=image.name, colorspace=colorspace.name))
    width, height = image.size
    pixels = np.empty(width * height * image.channels, np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(height, width, image.channels)
    if image.channels == 4 and np.any(pixels[..., 3] < 1.0) and image.alpha_mode != 'CHANNEL_PACKED':
        raise Unread(Message("its image '{image}' has transparent pixels", image=image.name))
    rgb = np.where(np.all(np.isfinite(pixels), axis=2, keepdims=True), pixels, 0.0)[..., :3]
    if not image.is_float and not colorspace.is_data:
        rgb = srgb_to_linear(rgb)
    return np.ascontiguousarray(rgb, np.float32)


def srgb_to_linear(values):
    values = np.asarray(values, np.float32)
    return np.where(values <= 0.04045, values / 12.92, ((values + 0.055) / 1.055) ** 2.4).astype(np.float32)


# --- any other world: Cycles renders it -----------------------------------------------------

RENDERED_SIZE = (512, 256)   # the equirectangular image a world is rendered into
RENDERED_SAMPLES = 16
SPOT_SCALE = 16              # a bright spot (a sun) rendered again this many times finer
SPOT_PAD = 3                 # pixels around it
SPOT_BRIGHTNESS = 64.0       # brighter than this many times the median pixel: a spot
SPOTS = 4                    # spots rendered again at most
_RENDERED = {}               # signature -> pixels: the last world rendered


@dataclass(frozen=True)
class _Spot:
    """A window of pixels [row, row + size) x [column, column + size) of the rendered image."""
    row: int
    column: int
    size: int


def rendered_world(scene, world, reason, warnings):
    """The world as Cycles renders it, into an equirectangular image (``RENDERED_SIZE``, box
    filtered; its brightest spots rendered again ``SPOT_SCALE`` times finer and averaged, so
    that a sun smaller than a pixel keeps its light), as a ``World``; ``reason`` says why."""
    signature = (world.name_full, scene.frame_current, _tree_signature(world.node_tree))
    if any(node.bl_idname == 'ShaderNodeLightPath' for node in _all_nodes(world.node_tree)):
        warnings.append(Message("World '{name}': its Light Path node is read as a camera ray sees it, not as the "
                                "rays that light a bake do", name=world.name))
    if not hasattr(bpy.types.Scene, 'cycles'):
        raise BakeError("World '{name}' ({reason}) is read through a Cycles render: enable the Cycles add-on",
                        name=world.name, reason=reason)
    if signature not in _RENDERED:
        _RENDERED.clear()
        _RENDERED[signature] = _render(scene, world)
    pixels = _RENDERED[signature]
    return World(world.name, (1.0, 1.0, 1.0), pixels, signature=('rendered', reason) + signature)


def _render(scene, world):
    with temporaries() as keep:
        copy = keep(world.copy())
        copy.cycles_visibility.camera = True   # the render looks at it, whatever the user's camera sees
        stage = keep(bpy.data.scenes.new(".LambertBake World"))
        stage.world, stage.frame_current = copy, scene.frame_current
        camera = keep(bpy.data.objects.new(".LambertBake World", keep(bpy.data.cameras.new(".LambertBake World"))))
        camera.data.type, camera.data.panorama_type = 'PANO', 'EQUIRECTANGULAR'
        camera.rotation_euler = (math.pi / 2, 0.0, -math.pi / 2)   # the Environment Texture's own directions
        stage.collection.objects.link(camera)
        stage.camera = camera
        _set_up(stage)
        pixels = _rendered_pixels(stage, *RENDERED_SIZE)
        for spot in _spots(pixels):
            finer = _rendered_pixels(stage, *(SPOT_SCALE * size for size in RENDERED_SIZE), spot)
            pixels[spot.row:spot.row + spot.size, spot.column:spot.column + spot.size] = \
                finer.reshape(spot.size, SPOT_SCALE, spot.size, SPOT_SCALE, 3).mean(axis=(1, 3))
    return np.ascontiguousarray(np.where(np.isfinite(pixels), pixels, 0.0), np.float32)


def _set_up(stage):
    render, cycles = stage.render, stage.cycles
    render.engine = 'CYCLES'
    cycles.device, cycles.samples, cycles.use_adaptive_sampling, cycles.use_denoising = 'CPU', RENDERED_SAMPLES, False, False
    cycles.pixel_filter_type, cycles.filter_width = 'BOX', 1.0   # each pixel the mean over its area
    render.resolution_percentage = 100
    render.image_settings.file_format, render.image_settings.color_depth = 'OPEN_EXR', '32'
    render.film_transparent = False


def _rendered_pixels(stage, width, height, spot=None):
    """The stage's render (H, W, 3) at ``width`` x ``height``, or only ``spot`` (its window
    in the coarse image) at that resolution, bottom row first."""
    render = stage.render
    render.resolution_x, render.resolution_y = width, height
    render.use_border = render.use_crop_to_border = spot is not None
    if spot is not None:
        coarse_width, coarse_height = RENDERED_SIZE
        render.border_min_x, render.border_max_x = spot.column / coarse_width, (spot.column + spot.size) / coarse_width
        render.border_min_y, render.border_max_y = spot.row / coarse_height, (spot.row + spot.size) / coarse_height
    with tempfile.TemporaryDirectory() as folder:
        render.filepath = os.path.join(folder, "world.exr")
        render_temporary(stage, write_still=True)
        if not os.path.isfile(render.filepath):   # Blender's writer only prints why
            raise BakeError("The world could not be rendered into {folder}: see Blender's messages (is the disk "
                            "full?)", folder=folder)
        image = bpy.data.images.load(render.filepath, check_existing=False)
        try:
            columns, rows = image.size
            pixels = np.empty(columns * rows * image.channels, np.float32)
            image.pixels.foreach_get(pixels)
        finally:
            bpy.data.images.remove(image)
    expected = (spot.size * SPOT_SCALE,) * 2 if spot else (height, width)
    pixels = pixels.reshape(rows, columns, -1)[..., :3]
    return pixels if pixels.shape[:2] == expected else pixels[:expected[0], :expected[1]]


def _spots(pixels):
    """The windows around the brightest spots, far brighter than most of the image."""
    brightness = pixels @ LUMINANCE.astype(np.float32)
    threshold = SPOT_BRIGHTNESS * max(float(np.median(brightness)), 1e-30)
    size = 2 * SPOT_PAD + 1
    height, width = brightness.shape
    spots = []
    while len(spots) < SPOTS:
        row, column = np.unravel_index(int(np.argmax(brightness)), brightness.shape)
        if brightness[row, column] <= threshold:
            break
        spot = _Spot(int(np.clip(row - SPOT_PAD, 0, height - size)), int(np.clip(column - SPOT_PAD, 0, width - size)),
                     size)
        brightness[spot.row:spot.row + size, spot.column:spot.column + size] = 0.0
        spots.append(spot)
    return spots


def _all_nodes(tree, seen=None):
    """The nodes of ``tree`` and of the node groups in it, all the way down."""
    seen = set() if seen is None else seen
    if tree is None or tree.name_full in seen:
        return
    seen.add(tree.name_full)
    for node in tree.nodes:
        yield node
        yield from _all_nodes(getattr(node, 'node_tree', None), seen)


def _tree_signature(tree, seen=None):
    """What a render of the tree depends on: every node's settings and socket values (an RGB
    or Value node keeps its value on its output) and every link, in it and in the node groups
    it uses, all the way down, with its images' files and settings, as a tuple."""
    seen = set() if seen is None else seen
    if tree is None or tree.name_full in seen:
        return ()
    seen.add(tree.name_full)
    parts = []
    for node in tree.nodes:
        settings = tuple((name, _value(getattr(node, name))) for name in node.bl_rna.properties.keys()
                         if name not in ('rna_type', 'location', 'width', 'select', 'dimensions', 'location_absolute'))
        sockets = tuple(_value(getattr(socket, 'default_value', None)) for socket in (*node.inputs, *node.outputs))
        parts.append((node.name, node.bl_idname, settings, sockets, _tree_signature(getattr(node, 'node_tree', None),
                                                                                     seen)))
    links = tuple((link.from_node.name, link.from_socket.identifier, link.to_node.name, link.to_socket.identifier,
                   link.is_muted) for link in tree.links)
    return (tree.name_full, tuple(parts), links)


def _value(value):
    if isinstance(value, bpy.types.ImageUser):
        return (value.frame_duration, value.frame_start, value.frame_offset, value.use_cyclic)
    if isinstance(value, bpy.types.Image):
        return ('image', value.name_full, value.filepath, value.source, value.colorspace_settings.name,
                value.alpha_mode, tuple(value.size), value.is_dirty)
    if isinstance(value, bpy.types.ID):
        return ('id', value.name_full)
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    try:
        return tuple(value)
    except TypeError:
        return repr(type(value))
