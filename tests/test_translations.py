# SPDX-License-Identifier: GPL-3.0-or-later
"""The interface in Portuguese: every title, label and option the add-on draws, and every
message it raises, warns or reports, has its translation, and where Blender is built with
translations, switching the language shows it."""

import ast
import pathlib
import string

import bpy
import pytest

from helpers import select_only
from lambert_bake import classes, translations
from lambert_bake.engine import OPTIONS, BakeError, kind_with_article
from lambert_bake.engine.bake.pipeline import OBJECT_KINDS
from lambert_bake.engine.compare.run import checked_specs
from lambert_bake.engine.options import BYTE_NOTE
from lambert_bake.kernels.errors import InputError
from lambert_bake.kernels.methods import MethodSpec
from lambert_bake.engine import errors as messages

PORTUGUESE = translations.TRANSLATIONS["pt_BR"]


def test_every_title_option_and_choice_has_a_portuguese_translation(addon):
    # The presets button's label is the last preset applied (Blender sets it): its own is "Bake Presets".
    panels = [cls.bl_label for cls in classes if issubclass(cls, bpy.types.Panel) and not hasattr(cls, 'preset_subdir')]
    panels.append("Bake Presets")
    operators = [cls.bl_label for cls in classes if issubclass(cls, bpy.types.Operator)]
    choices = [label for option in OPTIONS if option.choices for label, _ in option.choices.values()]
    labels = panels + [option.label for option in OPTIONS] + choices + [BYTE_NOTE, "Bake", "Bake All",
                                                                        "{count} mesh(es) selected"]
    missing = [label for label in labels if ("*", label) not in PORTUGUESE]
    missing += [label for label in operators if ("Operator", label) not in PORTUGUESE]
    assert not missing, missing


@pytest.mark.skipif(not bpy.app.build_options.international,
                    reason="this Blender is built without translations (the PyPI bpy module is): it has no languages")
def test_switching_to_portuguese_changes_a_label(addon):
    view = bpy.context.preferences.view
    language, translate = view.language, view.use_translate_interface
    try:
        view.language, view.use_translate_interface = 'pt_BR', True
        assert bpy.app.translations.pgettext_iface("Lights and Shadows") == "Luzes e sombras"
    finally:
        view.language, view.use_translate_interface = language, translate


# --- Messages: templates translated, then filled (engine/errors.py) ---------------------------------

SCANNED = ('engine', 'operators', 'kernels')
# Where a message is passed on, whatever builds it: an f-string there could never be translated.
PASSED_ON = {'report', 'report_text', 'refuse', 'stop', 'pause', 'Unread', '_warn_once'}


def message_makers():
    """The names that take a template first: BakeError, Message and the kernels' errors."""
    errors, found = [InputError], set()
    while errors:
        error = errors.pop()
        found.add(error.__name__)
        errors += error.__subclasses__()
    return found | {'BakeError', 'Message'}


def _called(node):
    return node.func.id if isinstance(node.func, ast.Name) else getattr(node.func, 'attr', None)


def _is_warning_append(node):
    owner = node.func.value if isinstance(node.func, ast.Attribute) and node.func.attr == 'append' else None
    return (isinstance(owner, ast.Name) and owner.id == 'warnings') or \
        (isinstance(owner, ast.Attribute) and owner.attr == 'warnings')


def scan(source, where="<source>"):
    """(templates, faults) of Python ``source``: the literal first argument of every message
    maker's call, and where a message is an f-string or a template is not a literal."""
    makers, templates, faults = message_makers(), [], []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        first = node.args[0] if node.args else None
        if isinstance(node.func, ast.Name) and node.func.id in makers:
            if isinstance(first, ast.Constant) and isinstance(first.value, str):
                templates.append(first.value)
            else:
                faults.append(f"{where}:{node.lineno}: {node.func.id} of a non-literal template")
        elif _is_warning_append(node) and not (isinstance(first, ast.Call) and _called(first) == 'Message'):
            faults.append(f"{where}:{node.lineno}: a warning that is not a Message")
        elif _called(node) in PASSED_ON and any(isinstance(arg, ast.JoinedStr) for arg in node.args):
            faults.append(f"{where}:{node.lineno}: an f-string passed to {_called(node)}")
    return templates, faults


def package_scan():
    """The scan of the package's .py files; errors.py, which passes the templates it is given
    on, is the messages' own machinery."""
    package = pathlib.Path(translations.__file__).parent
    templates, faults = [], []
    for folder in SCANNED:
        for path in sorted((package / folder).rglob('*.py')):
            if path.name != 'errors.py':
                found, wrong = scan(path.read_text(encoding='utf-8'), path.relative_to(package))
                templates += found
                faults += wrong
    return templates, faults


def test_every_message_the_package_raises_or_warns_has_a_portuguese_translation():
    templates, _ = package_scan()
    assert len(templates) > 100   # the scan found the package's messages
    missing = sorted({template for template in templates if ("*", template) not in PORTUGUESE})
    assert not missing, missing


def test_no_message_is_an_f_string_or_a_template_not_written_out():
    assert package_scan()[1] == []
    _, faults = scan('raise BakeError(f"Object {name}")\nwarnings.append(f"Skipped {name}")\n'
                     'result.warnings.append(text)\nMessage(template)\nself.report({"INFO"}, f"Baked {count}")\n'
                     'raise NotRepresentable(reason)\nraise BakeError("Object \'{name}\'", name=name)\n')
    assert len(faults) == 6, faults


def placeholders(text):
    """The fields of a template, with their conversions and format specs."""
    return sorted((name, conversion, spec) for _, name, spec, conversion in string.Formatter().parse(text)
                  if name is not None)


def test_each_translation_has_its_templates_placeholders():
    wrong = [(text, pt) for (context, text), pt in PORTUGUESE.items() if placeholders(text) != placeholders(pt)]
    assert not wrong, wrong


def test_each_object_kind_to_translate_reads_as_the_command_line_says_it():
    types = {item.identifier for item in bpy.types.Object.bl_rna.properties['type'].enum_items}
    assert set(OBJECT_KINDS) >= types - {'MESH'}   # and the kinds of other versions of Blender
    assert OBJECT_KINDS == {kind: kind_with_article(kind) for kind in OBJECT_KINDS}


@pytest.fixture
def in_portuguese(monkeypatch):
    """report_text's lookup as Blender's in Portuguese: the exact text, in the reports' context."""
    monkeypatch.setattr(messages, 'rpt_', lambda text: PORTUGUESE.get(("*", text), text))


def test_an_error_of_a_bake_is_reported_in_portuguese_with_its_fields_and_its_parts_translated(scene, in_portuguese):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    bpy.context.view_layer.update()   # a new object is in the layer's objects once it is updated
    select_only(camera)
    with pytest.raises(RuntimeError) as raised:
        bpy.ops.lambert_bake.bake()
    assert "Nenhuma malha selecionada (Ignorado 'Camera': é uma câmera, não uma malha): selecione os objetos de " \
           "malha a assar" in str(raised.value)


def test_a_kernels_error_wrapped_by_the_engine_is_translated_in_both_parts(in_portuguese):
    with pytest.raises(BakeError) as raised:
        checked_specs([MethodSpec('SQRT_TABLE', 1)])
    assert str(raised.value) == ("Method 1 of the list (SQRT_TABLE 1): Table size 1 is out of range: it must be "
                                 "from 2 to 1,000,001")
    assert messages.report_text(raised.value.message) == (
        "Método 1 da lista (SQRT_TABLE 1): O tamanho da tabela 1 está fora do intervalo: deve ser de 2 a 1,000,001")
