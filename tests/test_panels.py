# SPDX-License-Identifier: GPL-3.0-or-later
"""Drawing code, run against a layout double that records what is drawn, in every state."""

import types

import bpy
import pytest

from helpers import add_light, add_sphere, select_only, set_method_list
from lambert_bake.engine import LIVE
from lambert_bake.panels.options import draw_bake_options
from lambert_bake.panels import sidebar


UI = bpy.types.UILayout.bl_rna
ICONS = set(UI.functions['label'].parameters['icon'].enum_items.keys())


def check_call(function, args, kwargs):
    """Fail as Blender would on a call of UILayout.``function`` with these arguments: every
    keyword must be one of its RNA parameters, every icon one of Blender's icons."""
    parameters = {parameter.identifier: parameter for parameter in UI.functions[function].parameters
                  if not parameter.is_output}
    assert len(args) <= len(parameters), (function, args)
    for name, value in list(zip(parameters, args)) + list(kwargs.items()):
        assert name in parameters, f"UILayout.{function}() has no argument {name!r}"
        if parameters[name].type == 'ENUM':
            assert value in parameters[name].enum_items.keys(), f"UILayout.{function}({name}={value!r})"


class OperatorProperties:
    """What ``layout.operator`` returns: only the operator's own properties can be set."""

    def __init__(self, idname):
        module, name = idname.split('.')
        object.__setattr__(self, 'rna', getattr(getattr(bpy.ops, module), name).get_rna_type())

    def __setattr__(self, name, value):
        assert name in self.rna.properties, f"{self.rna.identifier} has no property {name!r}"


class LayoutDouble:
    """Stands in for bpy.types.UILayout: records props, operators and labels, and whether
    they are drawn enabled (the layout enabled and, for an operator, its poll passing, as
    Blender greys it out); checks every call's arguments and icons against UILayout's RNA,
    every drawn property and operator against Blender's."""

    def __init__(self, log=None, parent=None):
        object.__setattr__(self, 'log', [] if log is None else log)
        object.__setattr__(self, 'parent', parent)
        self.enabled = True

    def __setattr__(self, name, value):
        assert name in UI.properties, f"UILayout has no attribute {name!r}"
        object.__setattr__(self, name, value)

    def _child(self, function, *args, **kwargs):
        check_call(function, args, kwargs)
        return LayoutDouble(self.log, self)

    def row(self, *args, **kwargs):
        return self._child('row', *args, **kwargs)

    def column(self, *args, **kwargs):
        return self._child('column', *args, **kwargs)

    def box(self, *args, **kwargs):
        return self._child('box', *args, **kwargs)

    def grid_flow(self, *args, **kwargs):
        return self._child('grid_flow', *args, **kwargs)

    def _is_enabled(self):
        return self.enabled and (self.parent is None or self.parent._is_enabled())

    def prop(self, owner, name, **kwargs):
        check_call('prop', (owner, name), kwargs)
        assert name in owner.bl_rna.properties, name
        self.log.append(('prop', name, self._is_enabled()))

    def operator(self, idname, **kwargs):
        check_call('operator', (idname,), kwargs)
        module, name = idname.split('.')
        assert hasattr(getattr(bpy.ops, module), name), idname
        polls = getattr(getattr(bpy.ops, module), name).poll()
        self.log.append(('operator', idname, self._is_enabled() and polls, kwargs.get('text')))
        return OperatorProperties(idname)

    def separator(self, **kwargs):
        check_call('separator', (), kwargs)

    def popover(self, panel, **kwargs):
        check_call('popover', (panel,), kwargs)
        assert getattr(bpy.types, panel).is_registered, panel
        self.log.append(('popover', panel, self._is_enabled()))

    def label(self, **kwargs):
        check_call('label', (), kwargs)
        self.log.append(('label', kwargs.get('text', ""), self._is_enabled()))

    def template_list(self, list_type, list_id, owner, collection, active_owner, active, **kwargs):
        check_call('template_list', (list_type, list_id, owner, collection, active_owner, active), kwargs)
        drawer = next(c for c in bpy.types.UIList.__subclasses__() if c.__name__ == list_type)
        assert drawer.is_registered
        assert collection in owner.bl_rna.properties and isinstance(getattr(active_owner, active), int)
        items = getattr(owner, collection)
        for index, item in enumerate(items):
            drawer.draw_item(None, None, self, owner, item, 0, active_owner, active, index)
        self.log.append(('list', collection, len(items)))

    def names(self, kind):
        return [entry[1] for entry in self.log if entry[0] == kind]


def test_the_double_fails_where_blender_would(addon):
    layout = LayoutDouble()
    settings = bpy.context.scene.lambert_bake
    with pytest.raises(AssertionError, match="no argument 'txt'"):
        layout.prop(settings, "method", txt="Method")
    with pytest.raises(AssertionError, match="icon='NO_SUCH_ICON'"):
        layout.label(text="x", icon='NO_SUCH_ICON')
    with pytest.raises(AssertionError, match="has no attribute 'enable'"):
        layout.enable = False
    with pytest.raises(AssertionError, match="has no property 'atribute'"):
        layout.operator("lambert_bake.solo").atribute = "x"


def draw(panel_class, context, part='draw'):
    layout = LayoutDouble()
    getattr(panel_class, part)(types.SimpleNamespace(layout=layout, section=getattr(panel_class, 'section', None)),
                               context)
    return layout


OPTION_PANELS = (sidebar.VIEW3D_PT_lambert_bake_lights, sidebar.VIEW3D_PT_lambert_bake_world,
                 sidebar.VIEW3D_PT_lambert_bake_indirect, sidebar.VIEW3D_PT_lambert_bake_output,
                 sidebar.VIEW3D_PT_lambert_bake_method)


def context_for(scene):
    return types.SimpleNamespace(scene=scene, active_object=bpy.context.view_layer.objects.active,
                                 selected_objects=list(bpy.context.selected_objects))


@pytest.mark.parametrize('method', ['REFERENCE', 'SQRT_TABLE', 'INTEGRATED', 'FAST_RSQRT'])
@pytest.mark.parametrize('color_type', ['FLOAT_COLOR', 'BYTE_COLOR'])
@pytest.mark.parametrize('bake_type', ['LIGHTING', 'AO'])
def test_bake_options_grey_out_what_does_not_apply(scene, method, color_type, bake_type):
    settings = scene.lambert_bake
    settings.method, settings.color_type, settings.bake_type = method, color_type, bake_type
    context = context_for(scene)
    layouts = [draw(sidebar.VIEW3D_PT_lambert_bake_bake, context)] + [
        draw(panel, context, part) for panel in OPTION_PANELS for part in ('draw_header', 'draw')]
    drawn = {name: enabled for layout in layouts for kind, name, enabled, *_ in layout.log if kind == 'prop'}
    layout = LayoutDouble()
    draw_bake_options(layout, settings)   # all at once, as in one column
    assert {name: enabled for kind, name, enabled, *_ in layout.log if kind == 'prop'} == drawn
    assert set(drawn) == {'bake_type', 'method', 'table_size', 'rounding', 'domain', 'color_type', 'attribute_name',
                          'intensity', 'ambient', 'threads', 'shadows', 'shadow_samples', 'world', 'world_samples',
                          'adaptive_sampling', 'ao_distance', 'bounces', 'blend_mode', 'channel', 'normalize',
                          'topology_modifiers'}
    lighting = bake_type == 'LIGHTING'
    assert drawn['table_size'] == drawn['rounding'] == (lighting and method in ('SQRT_TABLE', 'INTEGRATED'))
    assert drawn['method'] == drawn['intensity'] == drawn['shadows'] == drawn['world'] == lighting
    assert drawn['ao_distance'] == (not lighting) and drawn['world_samples']
    assert drawn['adaptive_sampling'] == drawn['bounces'] == lighting
    assert drawn['domain']
    assert drawn['blend_mode'] and drawn['channel'] and drawn['normalize'] and drawn['topology_modifiers']
    assert any("sRGB" in text for text in layout.names('label')) == (color_type == 'BYTE_COLOR')


def test_every_panel_on_a_new_scene(scene):
    context = context_for(scene)
    bake = draw(sidebar.VIEW3D_PT_lambert_bake_bake, context)
    assert bake.names('label') == ["0 mesh(es) selected"]
    assert bake.names('operator') == ["lambert_bake.bake", "lambert_bake.bake_all"]
    assert draw(sidebar.RENDER_PT_lambert_bake, context).names('operator') == bake.names('operator')
    headers = {panel.bl_label: draw(panel, context, 'draw_header').log for panel in OPTION_PANELS}
    assert [entry[:2] for entry in headers["Lights and Shadows"]] == [('prop', 'shadows')]
    assert [entry[:2] for entry in headers["World"]] == [('prop', 'world')]
    assert not headers["Output"] and not headers["Method"]
    assert sidebar.VIEW3D_PT_lambert_bake_method.bl_options == {'DEFAULT_CLOSED'}
    compare = draw(sidebar.VIEW3D_PT_lambert_bake_compare, context)
    assert "The paper's methods:" in compare.names('label') and "INTEGRATED 2001" in compare.names('label')
    assert "lambert_bake.compare" in compare.names('operator')
    assert "wm.path_open" not in compare.names('operator')      # no results yet
    view = draw(sidebar.VIEW3D_PT_lambert_bake_view, context)
    assert ('operator', 'lambert_bake.side_by_side', False, None) in view.log   # nothing to lay out
    assert "Solo: run Compare first" in view.names('label')


@pytest.fixture
def compared_scene(scene, tmp_path):
    sphere = add_sphere()
    add_light('POINT', location=(2.0, -2.0, 3.0), energy=300.0)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location, camera.rotation_euler = (0.0, -7.0, 1.0), (1.45, 0.0, 0.0)
    scene.camera = camera
    select_only(sphere)
    set_method_list(scene, (('REFERENCE', 2001), ('INTEGRATED', 21), ('SQRT_TABLE', 201)))
    bpy.ops.lambert_bake.compare(directory=str(tmp_path))
    return sphere


@pytest.mark.skipif(not hasattr(bpy.utils, 'expose_bundled_modules'), reason="comparing needs OpenImageIO")
def test_every_panel_after_a_comparison_with_layout_and_live(compared_scene):
    scene = bpy.context.scene
    settings = scene.lambert_bake
    for index, expected in ((0, False), (1, True)):
        settings.compare_method_index = index   # REFERENCE has no table: its rounding is greyed out
        compare = draw(sidebar.VIEW3D_PT_lambert_bake_compare, context_for(scene))
        assert ('list', 'compare_methods', 3) in compare.log
        assert ('prop', 'rounding', expected) in compare.log
    assert "wm.path_open" in compare.names('operator')
    assert "INTEGRATED 21" in compare.names('label')           # the results table
    view = draw(sidebar.VIEW3D_PT_lambert_bake_view, context_for(scene))
    solo = [entry for entry in view.log if entry[0] == 'operator' and entry[1] == 'lambert_bake.solo']
    assert [entry[3] for entry in solo] == ["REFERENCE", "INTEGRATED 21", "SQRT_TABLE 201"]
    bpy.ops.lambert_bake.side_by_side()
    bpy.ops.lambert_bake.live_toggle()
    try:
        LIVE.rates["REFERENCE"].extend([120.0, 130.0])
        view = draw(sidebar.VIEW3D_PT_lambert_bake_view, context_for(scene))
        assert "lambert_bake.side_by_side_clear" in view.names('operator')
        assert "REFERENCE: 130 Hz" in view.names('label')
        assert ('operator', 'lambert_bake.live_toggle', True, "Stop Live Relighting") in view.log
    finally:
        bpy.ops.lambert_bake.live_toggle()
        bpy.ops.lambert_bake.side_by_side_clear()
        LIVE.rates.clear()


def test_every_property_has_a_tooltip(addon):
    """Every property of the add-on's operators and settings says what it does."""
    owners = [getattr(bpy.ops.lambert_bake, cls.bl_idname.split('.')[1]).get_rna_type()
              for cls in addon.classes if issubclass(cls, bpy.types.Operator)]
    owners += [cls.bl_rna for cls in addon.classes if issubclass(cls, bpy.types.PropertyGroup)]
    missing = [f"{owner.identifier}.{prop.identifier}" for owner in owners for prop in owner.properties
               if prop.identifier not in ('rna_type', 'name') and not prop.description]
    assert not missing, missing


@pytest.mark.parametrize('menu', ['VIEW3D_MT_object', 'VIEW3D_MT_paint_vertex'])
def test_the_object_and_vertex_paint_menus_have_both_bakes_once(addon, menu):
    addon.register()   # a second registration adds no second entry
    from lambert_bake.operators import bake
    drawn = [function for function in getattr(bpy.types, menu)._dyn_ui_initialize() if function is bake.draw_menu_entries]
    assert len(drawn) == 1
    assert draw(types.SimpleNamespace(draw=drawn[0]), bpy.context).names('operator') == [
        "lambert_bake.bake", "lambert_bake.bake_all"]


def test_the_bake_panel_has_the_presets_button(addon):
    layout = LayoutDouble()
    sidebar.VIEW3D_PT_lambert_bake_bake.draw_header_preset(types.SimpleNamespace(layout=layout), bpy.context)
    assert layout.log == [('popover', "LAMBERT_BAKE_PT_presets", True)]
