# SPDX-License-Identifier: GPL-3.0-or-later
"""Arrays to attributes: the color attribute a bake writes, checked before anything is written."""

import numpy as np

from ..errors import BakeError, Message

COLOR_TYPES = ('FLOAT_COLOR', 'BYTE_COLOR')
# Names Blender itself reads, and what for: never baked into, even with Overwrite (besides the
# required and the internal ones, whose '.' names hold topology, selection and hide flags).
BLENDER_ATTRIBUTES = {'material_index': Message("material indices"), 'sharp_face': Message("flat shading"),
                      'sharp_edge': Message("sharp edges"), 'crease_vert': Message("vertex creases"),
                      'crease_edge': Message("edge creases"), 'bevel_weight_vert': Message("vertex bevel weights"),
                      'bevel_weight_edge': Message("edge bevel weights"), 'custom_normal': Message("custom normals")}


def check_target(obj, name, domain, color_type, overwrite):
    """Raise BakeError unless ``name`` can take this bake on ``obj``'s mesh; True when an
    attribute of another kind is overwritten.

    An attribute of that name that is a color attribute of the same domain and type is
    reused.  Any other is an error unless ``overwrite`` is set; required and internal
    attributes (positions, topology) and those Blender itself uses (UV maps, material
    indices, sharpness, creases) are never overwritten.
    """
    mesh = obj.data
    if not name:
        raise BakeError("The attribute name is empty")
    if name.startswith('.'):
        raise BakeError("Attribute name '{name}' starts with '.', which Blender keeps for internal data", name=name)
    if name in obj.vertex_groups:   # it shares the attributes' names: Blender would name a new one '.001'
        raise BakeError("Attribute name '{name}' is a vertex group's on object '{object}': choose another name",
                        name=name, object=obj.name)
    use = Message("a UV map") if name in mesh.uv_layers else BLENDER_ATTRIBUTES.get(name)
    if use:
        raise BakeError("Attribute name '{name}' is Blender's own ({use}) on mesh '{mesh}': choose another name",
                        name=name, use=use, mesh=mesh.name)
    existing = mesh.attributes.get(name)
    if existing is None:
        return False
    if existing.data_type == color_type and existing.domain == domain:
        return False
    if not overwrite or existing.is_required or existing.is_internal:
        kind = Message("a color attribute") if existing.data_type in COLOR_TYPES else Message("an attribute")
        raise BakeError("Mesh '{mesh}' already has {kind} '{name}' ({type} on {domain}), not {color_type} on "
                        "{target_domain}: choose another name{or_overwrite}", mesh=mesh.name, kind=kind, name=name,
                        type=existing.data_type, domain=existing.domain, color_type=color_type, target_domain=domain,
                        or_overwrite="" if existing.is_required or existing.is_internal
                        else Message(", or enable Overwrite"))
    return True


def existing_colors(mesh, name, overwrites):
    """The RGBA rows (N, 4) float32, linear, that attribute ``name`` holds before the bake
    writes it, or None when it has none (missing, or of another kind that it overwrites)."""
    attribute = mesh.color_attributes.get(name)
    if attribute is None or overwrites:
        return None
    rgba = np.empty(len(attribute.data) * 4, np.float32)
    attribute.data.foreach_get('color', rgba)
    return rgba.reshape(-1, 4)


def write_colors(mesh, name, domain, color_type, rgba, overwrites):
    """Store RGBA rows (float32, linear) and make the attribute the active and render color.

    BYTE_COLOR takes the same linear values: Blender clamps them and encodes them as sRGB.
    """
    if overwrites:   # an attribute of another kind, which the bake's takes the place of
        mesh.attributes.remove(mesh.attributes[name])
    attribute = mesh.color_attributes.get(name)
    if attribute is None:
        attribute = mesh.color_attributes.new(name, color_type, domain)
        if attribute.name != name:   # a name taken by data no check knew of: never a '.001' of it
            mesh.attributes.remove(attribute)
            raise BakeError("Attribute name '{name}' is taken on mesh '{mesh}' by data that is not a color "
                            "attribute: choose another name", name=name, mesh=mesh.name)
    attribute.data.foreach_set('color', np.ascontiguousarray(rgba, dtype=np.float32).reshape(-1))
    colors = mesh.color_attributes
    # Setting a name that is already set still costs an RNA update: a re-bake skips it.
    if colors.active_color_name != name:
        colors.active_color_name = name
    if colors.default_color_name != name:
        colors.default_color_name = name
    mesh.update()
