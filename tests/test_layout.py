# SPDX-License-Identifier: GPL-3.0-or-later
"""The layout's rule, read from the source: kernels <- the engine's layers, each importing
only those below it <- the engine's API <- the operators, the panels and the command line,
which never import each other; no cycle between files; only operators/ defines operators."""

import ast
import pathlib

from conftest import REPO

OPERATOR_MODULES = {path.stem for path in (REPO / 'operators').glob('*.py')} - {'__init__'}
# The engine's layers, lowest first; a module imports only its own layer and those below.
ENGINE_LAYERS = ('kernels', 'engine.base', 'engine.scene', 'engine.rays', 'engine.bake', 'engine.compare',
                 'engine')
FRONTS = ('operators', 'panels', 'cli', 'translations')   # each may import its own package, the kernels and the engine's API


def layer(module):
    """The layer of a dotted module path inside the package."""
    parts = module.split('.')
    if parts[0] == 'engine' and len(parts) > 1:
        return 'engine.base' if parts[1] in ('errors', 'options', 'presets') else f"engine.{parts[1]}"
    return parts[0]   # kernels, engine (its API), operators, panels, cli, or the registration


def module_of(path):
    parts = path.relative_to(REPO).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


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
    for folder in ('kernels', 'engine', 'operators', 'panels'):
        yield from (REPO / folder).rglob('*.py')
    yield REPO / 'cli.py'
    yield REPO / 'translations.py'


def allowed(own, imported):
    if own in ENGINE_LAYERS:
        return imported in ENGINE_LAYERS and ENGINE_LAYERS.index(imported) <= ENGINE_LAYERS.index(own)
    return imported in (own, 'kernels', 'engine')


def test_imports_run_one_way():
    wrong = []
    for path in sources():
        own = layer(module_of(path))
        for module in imports(path):
            if not allowed(own, layer(module)):
                wrong.append(f"{path.relative_to(REPO)} imports {module}")
    assert not wrong, wrong


def test_the_fronts_use_only_the_engines_api():
    """Operators, panels and the command line import ``engine`` itself, never its modules."""
    deep = [f"{path.relative_to(REPO)} imports {module}" for path in sources()
            if layer(module_of(path)) in FRONTS for module in imports(path) if module.startswith('engine.')]
    assert not deep, deep


def test_no_cycle_between_files():
    modules = {module_of(path): path for path in sources()}

    def resolved(module):   # "from .x import y" may name a module x or a package x
        return module if module in modules else None
    graph = {module: {resolved(m) for m in imports(path)} - {None, module} for module, path in modules.items()}
    # A package's __init__ importing its own modules is its API, not a cycle.
    graph = {module: {m for m in targets if not m.startswith(module + '.')} for module, targets in graph.items()}
    state = {}

    def visit(module, trail):
        state[module] = 'open'
        for target in sorted(graph[module]):
            if state.get(target) == 'open':   # back on the trail: a cycle
                raise AssertionError(" -> ".join(trail[trail.index(target):] + [target]))
            if target not in state:
                visit(target, trail + [target])
        state[module] = 'done'
    for module in sorted(graph):
        if module not in state:
            visit(module, [module])


def test_the_layer_rule_sees_an_upward_import():
    assert not allowed('engine.rays', 'engine.bake') and not allowed('engine.scene', 'engine.rays')
    assert not allowed('panels', 'operators') and not allowed('operators', 'panels') and not allowed('cli', 'panels')
    assert not allowed('engine.compare', 'engine') and allowed('engine.compare', 'engine.scene')


def test_operator_classes_live_only_at_the_top_of_operators():
    for path in sources():
        tree = ast.parse(path.read_text())
        defines = [node.name for node in ast.walk(tree) if isinstance(node, ast.ClassDef) and '_OT_' in node.name]
        top_of_operators = path.parent == REPO / 'operators'
        assert top_of_operators or not defines, (path, defines)
    assert OPERATOR_MODULES == {'bake', 'compare', 'method_list', 'view', 'properties', 'poll', 'presets', 'modal'}
