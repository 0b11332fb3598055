# SPDX-License-Identifier: GPL-3.0-or-later
"""Drawing code, run against a layout double that records what is drawn."""

import types

import pytest

from lambert_bake.operators.options import BakeSettings
from lambert_bake.panels.bake_options import draw_bake_options
from lambert_bake.panels.sidebar import VIEW3D_PT_lambert_bake


class LayoutDouble:
    """Stands in for bpy.types.UILayout: records props, operators and labels, and
    whether they were drawn enabled."""

    def __init__(self, log=None, parent=None):
        self.log = [] if log is None else log
        self.parent = parent
        self.enabled = True
        self.use_property_split = self.use_property_decorate = False

    def column(self, **_):
        return LayoutDouble(self.log, self)

    row = column

    def _is_enabled(self):
        return self.enabled and (self.parent is None or self.parent._is_enabled())

    def prop(self, owner, name, **_):
        assert hasattr(owner, name), name
        self.log.append(('prop', name, self._is_enabled()))

    def operator(self, idname, **_):
        self.log.append(('operator', idname, self._is_enabled()))

    def label(self, text="", **_):
        self.log.append(('label', text, self._is_enabled()))


@pytest.mark.parametrize('method', ['REFERENCE', 'SQRT_TABLE', 'INTEGRATED'])
@pytest.mark.parametrize('color_type', ['FLOAT_COLOR', 'BYTE_COLOR'])
def test_bake_options_grey_out_what_does_not_apply(method, color_type):
    layout = LayoutDouble()
    draw_bake_options(layout, BakeSettings(method=method, color_type=color_type))
    drawn = {name: enabled for kind, name, enabled in layout.log if kind == 'prop'}
    assert set(drawn) == {'method', 'table_size', 'rounding', 'domain', 'color_type', 'attribute_name',
                          'intensity', 'ambient', 'threads'}
    assert drawn['table_size'] == drawn['rounding'] == (method != 'REFERENCE')
    labels = [text for kind, text, _ in layout.log if kind == 'label']
    assert any("sRGB" in text for text in labels) == (color_type == 'BYTE_COLOR')


def test_sidebar_offers_the_bake_button(addon):
    panel = types.SimpleNamespace(layout=LayoutDouble())
    VIEW3D_PT_lambert_bake.draw(panel, None)
    assert ('operator', 'lambert_bake.bake', True) in panel.layout.log
