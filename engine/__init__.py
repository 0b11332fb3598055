# SPDX-License-Identifier: GPL-3.0-or-later
"""The Blender-side engine: what the operators, the panels and the command line call, in layers
that import only downwards (``options`` and ``errors`` <- ``scene`` <- ``rays`` <- ``bake`` <-
``compare``).  See docs/design.md."""

import bpy

from . import rays, scene
from .bake import live
from .bake.live import LIVE
from .bake.job import Job
from .bake.pipeline import bake, bake_steps, kind_with_article
from .compare import side_by_side
from .compare.files import REPORT_JSON
from .compare.records import fill_method_list, listed_specs, record_results
from .compare.reports import strict_json
from .compare.run import compare, compare_steps
from .compare.side_by_side import compared_attributes, method_label
from .errors import BakeError, Message, report_text
from .options import (ADDON_PACKAGE, DOMAINS, METHOD_OPTIONS, OPTIONS, PREFERENCE_OPTIONS, SCENE_OPTIONS,
                      BakeSettings, Option, apply_preferences, layout_rows, settings_class)
from .presets import PRESET_SUBDIR, PRESETS, preset_file_name, preset_file_text, preset_values
from .scene.objects import view_layer_meshes

__all__ = ['ADDON_PACKAGE', 'BakeError', 'BakeSettings', 'DOMAINS', 'Job', 'LIVE', 'METHOD_OPTIONS', 'Message',
           'OPTIONS', 'Option', 'PREFERENCE_OPTIONS', 'PRESETS', 'PRESET_SUBDIR', 'REPORT_JSON', 'SCENE_OPTIONS',
           'apply_preferences', 'bake', 'bake_steps', 'compare', 'compare_steps', 'compared_attributes',
           'fill_method_list', 'kind_with_article', 'layout_rows', 'listed_specs', 'method_label', 'preset_file_name',
           'preset_file_text', 'preset_values', 'record_results', 'register', 'report_text', 'settings_class', 'side_by_side',
           'strict_json', 'unregister', 'view_layer_meshes']


class _Preferences:
    """A file loaded: its scenes' options never set take the preferences' defaults."""

    @staticmethod
    def loaded():
        apply_preferences(bpy.context, bpy.data.scenes)


PREFERENCES = _Preferences()


def register():
    scene.register()
    rays.register()
    live.register()
    scene.changes.CHANGES.subscribe(PREFERENCES)


def unregister():
    scene.changes.CHANGES.unsubscribe(PREFERENCES)
    live.unregister()
    rays.unregister()
    scene.unregister()
