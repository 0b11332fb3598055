# SPDX-License-Identifier: GPL-3.0-or-later
"""The layout's rule, read from the source: imports run one way, kernels <- engine <- the
operator classes, the panels and the command line; only operators/ defines operators."""

import ast
import pathlib

from conftest import REPO

OPERATOR_MODULES = {path.stem for path in (REPO / 'operators').glob('*.py')} - {'__init__'}


def layer(module):
    """The layer of a dotted module path inside the package."""
    parts = module.split('.')
    if parts[0] == 'kernels':
        return 'kernels'
    if parts[0] == 'operators' and len(parts) > 1 and parts[1] in ('baking', 'comparison', 'rays'):
        return 'engine'
    if parts[0] == 'operators':
        return 'operators'
    return parts[0]   # panels, cli, or the package's registration


def imports(path):
    """The package modules ``path`` imports, as dotted paths from the package root."""
    package = list(path.relative_to(REPO).parts[:-1])
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[:len(package) - node.level + 1]
            if node.module:            # from .x import y: the module x
                found.add('.'.join(base + node.module.split('.')))
            else:                      # from . import x, y: the modules x and y
                found.update('.'.join(base + [alias.name]) for alias in node.names)
    return found


def sources():
    for folder in ('kernels', 'operators', 'panels'):
        yield from (REPO / folder).rglob('*.py')
    yield REPO / 'cli.py'


ALLOWED = {'kernels': {'kernels'}, 'engine': {'kernels', 'engine'},
           'operators': {'kernels', 'engine', 'operators'}, 'panels': {'kernels', 'engine', 'operators', 'panels'},
           'cli': {'kernels', 'engine'}}


def test_imports_run_one_way():
    wrong = []
    for path in sources():
        own = layer('.'.join(path.relative_to(REPO).with_suffix('').parts))
        for module in imports(path):
            if layer(module) not in ALLOWED[own]:
                wrong.append(f"{path.relative_to(REPO)} imports {module}")
    assert not wrong, wrong


def test_operator_classes_live_only_at_the_top_of_operators():
    for path in sources():
        tree = ast.parse(path.read_text())
        defines = [node.name for node in ast.walk(tree) if isinstance(node, ast.ClassDef) and '_OT_' in node.name]
        top_of_operators = path.parent == REPO / 'operators'
        assert top_of_operators or not defines, (path, defines)
    assert OPERATOR_MODULES == {'bake', 'compare', 'method_list', 'view', 'options', 'settings', 'poll'}
