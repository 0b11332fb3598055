# SPDX-License-Identifier: GPL-3.0-or-later
"""The command line: ``blender -b -c lambert_bake SUBCOMMAND [FILES] [OPTIONS]``.

``main(argv) -> int`` is registered with ``bpy.utils.register_cli_command``; the PyPI bpy
module, which has no Blender binary, calls it through ``scripts/lambert_bake.py``.

Exit codes: 0 success; 1 usage or bad input (a message on stderr names the problem);
2 a failure during the work; 130 stopped by Ctrl+C (nothing written, nothing saved: the run
ends there).  Several files are processed in turn: one that fails does not stop the others,
and the run exits with the worst code.
"""

import argparse
from contextlib import contextmanager
import dataclasses
import os
import pathlib
import shutil
import signal
import sys
import threading
import time
import tomllib

import bpy

from .kernels.benchmark import kernel_throughput
from .kernels.methods import METHODS, benchmark_comparison, parse_method_specs
from .engine import (DOMAINS, OPTIONS, PRESET_SUBDIR, PRESETS, BakeError, BakeSettings, Job, bake_steps,
                     compare_steps, kind_with_article, listed_specs, preset_file_name, preset_values, record_results,
                     strict_json, view_layer_meshes)

OK, BAD_INPUT, FAILURE, CANCELLED = 0, 1, 2, 130
SCHEMA_VERSION = 1   # of every JSON document printed: a new key keeps it, a changed or removed one bumps it
PROGRESS_AFTER, PROGRESS_EVERY = 1.0, 0.5   # seconds: a job's progress on stderr once it runs this long, this often
BENCH_VERTICES_MAX = 100_000_000   # the bench's random vertices: beyond, their arrays outgrow most machines


class UsageError(Exception):
    """Bad arguments or input: exit code 1."""


class Cancelled(Exception):
    """Ctrl+C: the work stopped where it was, having written nothing: exit code 130."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{self.prog}: {message}")


def _parser():
    parser = _Parser(prog="lambert_bake", description="Lambert Bake from the command line: bake, compare, "
                     "bench and list methods, on the given .blend files or on the open one.")
    parser.add_argument('--version', action='version', version=f"lambert_bake {_version()}")
    commands = parser.add_subparsers(dest='command', required=True, parser_class=_Parser)
    bake = commands.add_parser('bake', help="bake Lambert lighting into a color attribute",
                               description="Bake Lambert lighting into a color attribute of each file's meshes.")
    _add_files_and_common(bake)
    _add_scope(bake)
    bake.add_argument('--preset', metavar='NAME', help="start from a bake preset: " + ", ".join(PRESETS)
                      + ", or one of yours")
    bake.add_argument('--defaults', action='store_true',
                      help="start from the default options, not the file's saved settings")
    add_bake_options(bake, given_only=True)
    compare = commands.add_parser('compare', help="compare methods and write the paper's figures",
                                  description="Compare methods on each file's meshes; write renders, masks, "
                                              "a chart and report.json/report.md into a new folder of --out.")
    _add_files_and_common(compare)
    _add_scope(compare)
    compare.add_argument('--methods', default=None, metavar='SPEC',
                         help="comma-separated METHOD[:TABLE_SIZE[:ROUNDING]], e.g. REFERENCE,INTEGRATED:21 "
                              "(default: the file's list, or the paper's)")
    compare.add_argument('--out', required=True, metavar='DIR', help="folder that receives the run's subfolder")
    compare.add_argument('--domain', type=str.upper, choices=list(DOMAINS), default=None,
                         help="POINT or CORNER (default: the file's setting)")
    compare.add_argument('--drop-attributes', action='store_true',
                         help="remove the compared attributes afterwards (default: keep them)")
    bench = commands.add_parser('bench', help="print kernel throughput on this machine",
                                description="Print each method's kernel throughput on this machine.")
    bench.add_argument('--vertices', type=int, default=1_000_000, help="random vertices (default 1,000,000)")
    bench.add_argument('--lights', type=int, default=1, help="point lights (default 1)")
    bench.add_argument('--threads', type=int, default=1, help="threads, 0 for every core (default 1)")
    bench.add_argument('--json', action='store_true', help="print a machine-readable summary on stdout")
    methods = commands.add_parser('methods', help="list the methods", description="List the method registry.")
    methods.add_argument('--json', action='store_true', help="print a machine-readable list on stdout")
    return parser


def _add_files_and_common(parser):
    parser.add_argument('files', nargs='*', metavar='FILE.blend',
                        help=".blend files to work on, in turn (default: the file already open)")
    parser.add_argument('--save', action='store_true', help="write each file back")
    parser.add_argument('--save-as', metavar='PATH', help="write the (single) file to PATH")
    parser.add_argument('--json', action='store_true', help="print a machine-readable summary on stdout")
    parser.add_argument('--quiet', action='store_true', help="print nothing but errors (and --json)")


def _add_scope(parser):
    parser.add_argument('--objects', default='all', metavar='NAMES|all',
                        help="comma-separated mesh object names, or all (default)")
    parser.add_argument('--lights', default='all', metavar='NAMES|all',
                        help="comma-separated light object names, or all (default)")


def add_bake_options(parser, options=OPTIONS, given_only=False):
    """An argument per bake option of the engine's table: ``--name`` (or its flag), its
    tooltip as help, its choices, its default; on/off options take ``--no-name`` too.
    ``given_only``: an option not given is left out of the arguments (the file's or a
    preset's value stands)."""
    for option in options:
        keywords = {'dest': option.name, 'default': argparse.SUPPRESS if given_only else option.default,
                    'help': _help(option, given_only)}
        if option.kind == 'BOOL':
            keywords['action'] = argparse.BooleanOptionalAction
        elif option.kind == 'ENUM':
            keywords.update(type=str.upper, choices=list(option.choices))
        elif option.kind == 'COLOR':
            keywords.update(type=_color, metavar='R,G,B')
        else:
            keywords['type'] = {'INT': int, 'FLOAT': float, 'STRING': str}[option.kind]
        parser.add_argument(option.command_line_flag, **keywords)
        if option.name == 'overwrite':   # its old name, still taken
            parser.add_argument('--replace', **{**keywords, 'help': argparse.SUPPRESS})


def _version():
    manifest = pathlib.Path(__file__).with_name('blender_manifest.toml').read_text(encoding='utf-8')
    return tomllib.loads(manifest)['version']


def _help(option, given_only=False):
    default = ("on" if option.default else "off") if option.kind == 'BOOL' else option.default
    start = "the file's setting, else " if given_only and option.scene else ""
    text = f"{option.description} (default: {start}{default})"
    return text.replace('%', '%%')   # argparse formats help with %


def _color(text):
    try:
        values = tuple(float(value) for value in text.split(','))
    except ValueError:
        values = ()
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"{text!r} is not R,G,B")
    return values


def _write(stream, text):
    """A line on ``stream``; one that cannot be written (closed, full, gone) is dropped, as a
    line nobody can read: the exit code and the JSON summary still say what happened."""
    try:
        print(text, file=stream, flush=True)
    except (OSError, ValueError, AttributeError):
        pass


class _Output:
    """Human lines on stderr (or nothing with --quiet); --json keeps stdout for the summary."""

    def __init__(self, args):
        self.quiet = getattr(args, 'quiet', False)
        self.json = getattr(args, 'json', False)

    def info(self, text):
        if not self.quiet:
            _write(sys.stderr if self.json else sys.stdout, text)

    def progress(self, text):
        if not self.quiet:
            _write(sys.stderr, text)

    @staticmethod
    def error(text):
        _write(sys.stderr, f"lambert_bake: error: {text}")


def main(argv):
    """Run one command line; returns the exit code."""
    argv = list(argv)
    try:
        args = _parser().parse_args(argv)
    except UsageError as error:
        return _usage_error(str(error).split(': ', 1)[-1], argv)
    except SystemExit as done:  # --help
        return OK if not done.code else BAD_INPUT
    output = _Output(args)
    if args.command == 'methods':
        return _list_methods(args, output)
    if args.command == 'bench':
        return _bench(args, output)
    return _run_on_files(args, output)


def _usage_error(message, argv, command=None):
    """Bad arguments: the message on stderr, and with --json a summary on stdout too; exit 1."""
    _Output.error(message)
    if '--json' in argv:
        known = next((argument for argument in argv if argument in ('bake', 'compare', 'bench', 'methods')), None)
        _write(sys.stdout, _json({'command': command or known, 'exit': BAD_INPUT, 'error': message}))
    return BAD_INPUT


@contextmanager
def _blender_prints_to(stream):
    """Blender prints to the process's stdout (file read, file saved): send it to ``stream``'s
    descriptor meanwhile, so that stdout carries only the JSON summary, or nothing."""
    if stream is None:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(stream.fileno(), 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _list_methods(args, output):
    rows = [{'identifier': method.identifier, 'label': method.label, 'equation': method.equation,
             'parameters': [parameter.name for parameter in method.parameters], 'description': method.description}
            for method in METHODS.values()]
    if args.json:
        print(_json({'command': 'methods', 'methods': rows}))
    else:
        for row in rows:
            parameters = f" [{', '.join(row['parameters'])}]" if row['parameters'] else ""
            print(f"{row['identifier']:<11} {row['equation']:<22} {row['description']}{parameters}")
    return OK


def _bench(args, output):
    if not (1 <= args.vertices <= BENCH_VERTICES_MAX and 1 <= args.lights <= 1024):
        return _usage_error(f"--vertices must be from 1 to {BENCH_VERTICES_MAX:,} and --lights from 1 to 1,024",
                            ['--json'] if args.json else [], 'bench')
    if args.threads < 0:
        return _usage_error(f"--threads must be 0 (every core) or more, not {args.threads}",
                            ['--json'] if args.json else [], 'bench')
    rows = kernel_throughput(benchmark_comparison(), args.vertices, args.lights, args.threads)
    for row in rows:
        output.progress(f"  {row['method']}: {row['mvl_per_s']:.1f} M vertex-lights/s")
    if args.json:
        print(_json({'command': 'bench', 'vertices': args.vertices, 'lights': args.lights, 'threads': args.threads,
                     'results': rows}))
    else:
        print(f"{'method':<16} {'median ms':>10} {'M vertex-lights/s':>18}")
        for row in rows:
            print(f"{row['method']:<16} {row['median_ms']:>10.2f} {row['mvl_per_s']:>18.1f}")
    return OK


def _run_on_files(args, output):
    argv = ['--json'] if args.json else []
    if args.save_as and len(args.files) > 1:
        return _usage_error("--save-as takes one file; use --save to write several back", argv, args.command)
    if args.save and not args.files and not bpy.data.filepath:
        return _usage_error("--save needs a file that was opened or saved before; use --save-as", argv, args.command)
    if args.command == 'compare' and args.methods is not None:
        try:
            # An empty spec is an empty list, which the comparison refuses as the panel's would be.
            args.specs = parse_method_specs(args.methods) if args.methods.strip() else []
        except ValueError as error:
            return _usage_error(str(error), argv, args.command)
    files = args.files or [None]
    quiet = open(os.devnull, 'w') if args.quiet else None
    try:
        with _blender_prints_to(quiet or (sys.stderr if args.json else None)), _interruptible() as asked:
            args.interrupted = asked
            summary = _process(args, output, files)
    finally:
        if quiet:
            quiet.close()
    if args.json:
        print(_json(summary))
    return summary['exit']


def _json(document):
    """A JSON document as printed: its schema version first."""
    return strict_json({'schema_version': SCHEMA_VERSION, **document})


def _process(args, output, files):
    summary = {'command': args.command, 'cancelled': False, 'files': []}
    for number, path in enumerate(files, 1):
        name = path or bpy.data.filepath or "(the open file)"
        output.progress(f"[{number}/{len(files)}] {name}: {args.command}")
        record = {'file': name}
        try:
            if path is not None:
                _open(path)
            record.update(_work(args, output))
            record['saved'] = _save(args)
            record['exit'] = OK
        except Cancelled:
            record.update(exit=CANCELLED, error="cancelled", cancelled=True)
            _Output.error(f"{name}: cancelled: nothing was written or saved")
            summary['files'].append(record)
            summary['cancelled'] = True
            break   # Ctrl+C stops the whole run, not one file
        except (UsageError, BakeError) as error:
            record.update(exit=BAD_INPUT, error=str(error))
            _Output.error(f"{name}: {error}")
        except Exception as error:  # noqa: BLE001  a failure in one file must not stop the others
            record.update(exit=FAILURE, error=f"{type(error).__name__}: {error}")
            _Output.error(f"{name}: failed: {type(error).__name__}: {error}")
        summary['files'].append(record)
    failed = [record for record in summary['files'] if record['exit'] != OK]
    summary['exit'] = max((record['exit'] for record in summary['files']), default=OK)
    if len(files) > 1:
        output.progress(f"{len(files) - len(failed)} of {len(files)} file(s) done"
                        + (f", {len(failed)} failed: " + ", ".join(r['file'] for r in failed) if failed else ""))
    return summary


def _open(path):
    if os.path.isdir(path):
        raise UsageError(f"{path} is a directory, not a .blend file")
    if not os.path.isfile(path):
        raise UsageError(f"no such file: {path}")
    bpy.ops.wm.open_mainfile(filepath=os.path.abspath(path))


def _save(args):
    if args.save_as:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save_as))
        return args.save_as
    if args.save:
        bpy.ops.wm.save_mainfile()
        return bpy.data.filepath
    return None


def _scope(args):
    """The mesh objects and light names the arguments name, checked against the file."""
    view_layer = bpy.context.view_layer
    if args.objects == 'all':
        objects = view_layer_meshes(view_layer)
        if not objects:
            raise UsageError(f"no meshes in the view layer '{view_layer.name}' of the scene '{bpy.context.scene.name}'")
    else:
        names = list(dict.fromkeys(name.strip() for name in args.objects.split(',') if name.strip()))   # once each
        unknown = [name for name in names if name not in bpy.data.objects]
        if unknown:
            raise UsageError(f"unknown object(s): {', '.join(unknown)}")
        objects = [bpy.data.objects[name] for name in names]
        for obj in objects:
            if obj.type != 'MESH':
                raise UsageError(f"'{obj.name}' is {kind_with_article(obj.type)}, not a mesh")
    light_names = None
    if args.lights != 'all':
        light_names = {name.strip() for name in args.lights.split(',') if name.strip()}
        unknown = sorted(name for name in light_names if bpy.data.objects.get(name) is None
                         or bpy.data.objects[name].type != 'LIGHT')
        if unknown:
            raise UsageError(f"unknown light(s): {', '.join(unknown)}")
    return objects, light_names


def _work(args, output):
    objects, light_names = _scope(args)
    if args.command == 'bake':
        settings = _bake_settings(args)
        result = _run_job(Job(bake_steps(bpy.context, settings, objects, light_names=light_names)), args, output)
        for warning in result.warnings:
            output.info(f"  warning: {warning}")
        output.info(f"  {result.summary(settings)}")
        return {'objects': result.objects, 'elements': result.elements, 'lights': result.lights,
                'world': result.world, 'milliseconds': result.milliseconds, 'normalization': result.normalization,
                'clamped': result.clamped, 'warnings': result.warnings}
    return _compare(args, output, objects, light_names)


def _bake_settings(args):
    """The file's saved settings (or the defaults, with --defaults), then the preset's, then
    the options given."""
    saved = BakeSettings() if args.defaults else BakeSettings.from_properties(bpy.context.scene.lambert_bake)
    values = {option.name: getattr(saved, option.name) for option in OPTIONS}
    if args.preset:
        values.update(_preset(args.preset))
    values.update({option.name: getattr(args, option.name) for option in OPTIONS if hasattr(args, option.name)})
    return BakeSettings(**values)


def _preset(name):
    """A preset's values, as the presets menu would apply them: its file's (the user's, or a
    shipped one the user may have changed), else the shipped one's."""
    for folder in bpy.utils.preset_paths(PRESET_SUBDIR):
        path = pathlib.Path(folder, preset_file_name(name))
        if path.is_file():
            return preset_values(path.read_text(encoding='utf-8'))
    if name in PRESETS:
        return PRESETS[name]
    raise UsageError(f"no preset {name!r}: choose one of {', '.join(PRESETS)} or one you added")


@contextmanager
def _interruptible():
    """While the work runs, Ctrl+C (SIGINT) asks it to stop at its next step; a second
    Ctrl+C interrupts the step under way."""
    asked = threading.Event()

    def interrupt(*_):
        if asked.is_set():
            raise KeyboardInterrupt
        asked.set()
    previous = signal.signal(signal.SIGINT, interrupt)
    try:
        yield asked
    finally:   # None: Blender's own handler, not Python's (blender -b installs one)
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)


def _run_job(job, args, output, discard=None):
    """The job's steps, until its end or Ctrl+C (Cancelled); its progress on stderr once it
    has run a second.  ``discard(result)`` undoes what a job that ended as Ctrl+C came wrote."""
    start = shown = time.perf_counter()
    while job.step():
        if args.interrupted.is_set():
            job.cancel()
            raise Cancelled()
        now = time.perf_counter()
        if now - start >= PROGRESS_AFTER and now - shown >= PROGRESS_EVERY:
            output.progress(f"  {job.text}")
            shown = now
    if args.interrupted.is_set():   # during the last step, which wrote: the file is not saved
        if discard:
            discard(job.result)
        raise Cancelled()
    return job.result


def _compare(args, output, objects, light_names):
    scene_settings = bpy.context.scene.lambert_bake
    specs = args.specs if args.methods is not None else listed_specs(scene_settings)
    settings = BakeSettings.from_properties(scene_settings)
    if args.domain:
        settings = dataclasses.replace(settings, domain=args.domain)
    folder, report = _run_job(Job(compare_steps(bpy.context, settings, specs, args.out, not args.drop_attributes,
                                                objects=objects, light_names=light_names)), args, output,
                              discard=lambda result: shutil.rmtree(result[0], ignore_errors=True))
    record_results(scene_settings, folder, report)
    output.info(f"  compared {len(report['methods'])} methods: wrote {folder}")
    return {'folder': str(folder), 'report': scene_settings.last_compare_report,
            'methods': [{key: entry[key] for key in ('method', 'table_size', 'rounding', 'kernel_ms_median',
                                                     'mvl_per_s', 'image_eq6_percent', 'vertex_mean_abs_error')}
                        for entry in report['methods']]}
