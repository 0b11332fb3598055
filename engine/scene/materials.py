# SPDX-License-Identifier: GPL-3.0-or-later
"""The casters' surface colours (albedo) that bounced light takes, read from their materials
as Cycles shades them where that is exact.  See docs/design.md."""

import numpy as np

from ..errors import Message
from .objects import uses_nodes

# Cycles' surface where an object has no material: a diffuse BSDF of this colour.
DEFAULT_ALBEDO = (0.8, 0.8, 0.8)
DIFFUSE_SHADERS = {'ShaderNodeBsdfDiffuse': 'Color', 'ShaderNodeBsdfPrincipled': 'Base Color'}


def slot_albedos(obj, warnings, named):
    """The albedo (S, 3) float32 of each material slot of ``obj`` (at least one row: an
    object without materials is Cycles' default grey); a material whose colour is not a
    constant is taken at its viewport colour, with a warning (``named``: materials warned of)."""
    slots = [slot.material for slot in obj.material_slots] or [None]
    return np.array([material_albedo(material, warnings, named) for material in slots], np.float32)


def material_albedo(material, warnings, named):
    if material is None:
        return DEFAULT_ALBEDO
    if not uses_nodes(material):
        return tuple(material.diffuse_color[:3])
    node = _surface_node(material.node_tree)
    if node is None:   # no surface: black in Cycles
        return (0.0, 0.0, 0.0)
    if node.bl_idname not in DIFFUSE_SHADERS:
        reason = Message("its Surface is a {node} node", node=node.name)
    else:
        color = node.inputs[DIFFUSE_SHADERS[node.bl_idname]]
        if not color.is_linked:
            return tuple(color.default_value[:3])
        reason = Message("the {socket} of its {node} node comes from another node", socket=color.name,
                         node=node.name)
    if material.name_full not in named:
        named.add(material.name_full)
        warnings.append(Message("Material '{name}': {reason}, so bounced light takes its Viewport Display colour",
                                name=material.name, reason=reason))
    return tuple(material.diffuse_color[:3])


def _surface_node(tree):
    outputs = [node for node in tree.nodes if node.bl_idname == 'ShaderNodeOutputMaterial'
               and node.target in ('ALL', 'CYCLES')]
    active = [node for node in outputs if node.is_active_output] or outputs
    if not active or not active[0].inputs['Surface'].is_linked:
        return None
    link = active[0].inputs['Surface'].links[0]
    return None if link.is_muted or not link.is_valid or link.from_node.mute else link.from_node
