# SPDX-License-Identifier: GPL-3.0-or-later
"""The casters' surface colours (albedo) that bounced light takes, read from their materials
as Cycles shades them where that is exact: a diffuse shader's colour, constant, from a colour
attribute or from an image texture at the mesh's UVs.  See docs/design.md."""

from dataclasses import dataclass

import numpy as np

from ..errors import Message
from .objects import read_array, uses_nodes
from .world import Unread, active_output, image_pixels, linked_node

# Cycles' surface where an object has no material: a diffuse BSDF of this colour.
DEFAULT_ALBEDO = (0.8, 0.8, 0.8)
DIFFUSE_SHADERS = {'ShaderNodeBsdfDiffuse': 'Color', 'ShaderNodeBsdfPrincipled': 'Base Color'}


@dataclass(frozen=True)
class SurfaceColour:
    """A material slot's albedo: ``rgb`` (linear), or the colour attribute ``attribute`` at
    each corner, or ``image`` (pixels (H, W, 3) linear) at the UV map ``uv_map`` ('' the
    active render one); and the light it emits."""
    rgb: tuple = DEFAULT_ALBEDO
    attribute: str = None
    image: np.ndarray = None
    uv_map: str = ''
    emission: tuple = (0.0, 0.0, 0.0)   # radiance: colour times strength


def slot_colours(obj, warnings, named, images):
    """The SurfaceColour of each material slot of ``obj`` (at least one: an object without
    materials is Cycles' default grey); a colour not read exactly is the material's viewport
    colour, with a warning naming it (``named``: materials warned of; ``images``: pixels by
    image, read once; None: none read)."""
    return [surface_colour(slot.material, warnings, named, images) for slot in obj.material_slots] \
        or [SurfaceColour()]


def surface_colour(material, warnings, named, images):
    if material is None:
        return SurfaceColour()
    if not uses_nodes(material):
        return SurfaceColour(tuple(material.diffuse_color[:3]))
    try:
        return _node_colour(material.node_tree, images)
    except Unread as unread:
        if material.name_full not in named:
            named.add(material.name_full)
            warnings.append(Message("Material '{name}': {reason}, so bounced light takes its Viewport Display "
                                    "colour", name=material.name, reason=unread.reason))
        return SurfaceColour(tuple(material.diffuse_color[:3]))


def _node_colour(tree, images):
    node = _linked(_active_output(tree).inputs['Surface'])
    if node is None:   # no surface: black in Cycles
        return SurfaceColour((0.0, 0.0, 0.0))
    if node.bl_idname == 'ShaderNodeEmission':
        return SurfaceColour((0.0, 0.0, 0.0), emission=_emission(node, 'Color', 'Strength'))
    if node.bl_idname not in DIFFUSE_SHADERS:
        raise Unread(Message("its Surface is a {node} node", node=node.name))
    emission = _emission(node, 'Emission Color', 'Emission Strength') if 'Emission Strength' in node.inputs \
        else (0.0, 0.0, 0.0)
    socket = node.inputs[DIFFUSE_SHADERS[node.bl_idname]]
    source = _linked(socket)
    if source is None:
        return SurfaceColour(tuple(socket.default_value[:3]), emission=emission)
    if source.bl_idname == 'ShaderNodeVertexColor':
        return SurfaceColour(attribute=source.layer_name, emission=emission)
    if source.bl_idname == 'ShaderNodeAttribute' and source.attribute_type == 'GEOMETRY':
        return SurfaceColour(attribute=source.attribute_name, emission=emission)
    if source.bl_idname == 'ShaderNodeTexImage':
        return _image_colour(source, images, emission)
    raise Unread(Message("the {socket} of its {node} node comes from a {source} node", socket=socket.name,
                          node=node.name, source=source.name))


def _emission(node, colour, strength):
    """A node's emitted radiance (its colour times its strength), both constants."""
    sockets = [node.inputs[colour], node.inputs[strength]]
    for socket in sockets:
        if _linked(socket) is not None:
            raise Unread(Message("the {socket} of its {node} node comes from another node", socket=socket.name,
                                 node=node.name))
    return tuple(float(sockets[1].default_value) * value for value in sockets[0].default_value[:3])


def _image_colour(texture, images, emission):
    image = texture.image
    if image is None or texture.projection != 'FLAT' or texture.extension != 'REPEAT':
        raise Unread(Message("its {node} node has no image, or is not a flat repeated one", node=texture.name))
    vector = _linked(texture.inputs['Vector'])
    uv_map = ''
    if vector is not None:
        if vector.bl_idname == 'ShaderNodeUVMap':
            uv_map = vector.uv_map
        elif not (vector.bl_idname == 'ShaderNodeTexCoord' and texture.inputs['Vector'].links[0].from_socket.name == 'UV'):
            raise Unread(Message("its {node} node's vector comes from a {source} node", node=texture.name,
                                  source=vector.name))
    if images is None:   # only its emission is asked for
        return SurfaceColour(emission=emission)
    if image.name_full not in images:
        images[image.name_full] = image_pixels(image)
    return SurfaceColour(image=images[image.name_full], uv_map=uv_map, emission=emission)


def _active_output(tree):
    return active_output(tree, 'ShaderNodeOutputMaterial', Message("it has no Material Output"))


def _linked(socket):
    """The node linked into ``socket``, or None."""
    return linked_node(socket) if socket.is_linked else None


def emits(obj, named):
    """Whether a material of ``obj`` emits light (``named``: materials already seen, with whether)."""
    for slot in obj.material_slots:
        material = slot.material
        if material is not None and material.name_full not in named:
            named[material.name_full] = any(surface_colour(material, [], set(), None).emission)
        if material is not None and named[material.name_full]:
            return True
    return False


def corner_albedo(mesh, corners, materials, colours):
    """The albedo (T, 3, 3) at each corner of a mesh's triangles (``corners``: their corners
    (T, 3), ``materials``: their slots (T,)), and where an image gives it: (each triangle's
    image (T,), -1 none, among ``colours``' images, and the corners' UVs (T, 3, 2)) or None."""
    slot = np.minimum(materials, len(colours) - 1)
    albedo = np.ones(corners.shape + (3,), np.float32)
    image_of, uvs = None, None
    read = {}
    for number, colour in enumerate(colours):
        chosen = slot == number
        if not chosen.any():
            continue
        if colour.attribute is not None:
            albedo[chosen] = _corner_colours(mesh, colour.attribute, read)[corners[chosen]]
        elif colour.image is not None:
            if uvs is None:
                image_of, uvs = np.full(len(corners), -1, np.int32), np.zeros(corners.shape + (2,), np.float32)
            image_of[chosen] = number
            uvs[chosen] = _corner_uvs(mesh, colour.uv_map, read)[corners[chosen]]
        else:
            albedo[chosen] = colour.rgb
    return albedo, None if uvs is None else (image_of, uvs)


def _corner_colours(mesh, name, read):
    """A colour attribute's linear RGB at each corner (C, 3): '' the active render one; white
    where the mesh has none (as Cycles)."""
    key = ('colour', name)
    if key not in read:
        attributes = mesh.color_attributes
        attribute = attributes.get(name) if name else (attributes[attributes.render_color_index]
                                                        if attributes.render_color_index >= 0 else None)
        if attribute is None:
            attribute = mesh.attributes.get(name) if name else None
        read[key] = _per_corner(mesh, attribute)
    return read[key]


def _per_corner(mesh, attribute):
    corners = len(mesh.loops)
    if attribute is None or attribute.domain not in ('POINT', 'CORNER'):
        return np.ones((corners, 3), np.float32)
    field = 'color' if attribute.data_type in ('FLOAT_COLOR', 'BYTE_COLOR') else 'vector'
    width = 4 if field == 'color' else 3
    values = read_array(attribute.data, field, len(attribute.data), width, np.float32)[:, :3]
    if attribute.domain == 'POINT':
        values = values[read_array(mesh.attributes['.corner_vert'].data, 'value', corners, 1, np.int32)]
    return values


def _corner_uvs(mesh, name, read):
    """A UV map's coordinates at each corner (C, 2): '' the active render one; 0 without one."""
    key = ('uv', name)
    if key not in read:
        layers = mesh.uv_layers
        layer = layers.get(name) if name else next((uv for uv in layers if uv.active_render), None)
        read[key] = read_array(layer.uv, 'vector', len(mesh.loops), 2, np.float32) if layer is not None \
            else np.zeros((len(mesh.loops), 2), np.float32)
    return read[key]
