# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison's folder and files: their names, a new folder per run, and writes that no
reader sees half done."""

from contextlib import contextmanager
import datetime
import errno
import os
import pathlib
import shutil

import bpy

from ..errors import BakeError, Message

CONTACT_SHEET = "contact_sheet.png"
CHART = "chart.png"
REPORT_JSON = "report.json"
REPORT_MD = "report.md"


def render_file(spec):
    return f"{spec.key}.png"


def absdiff_file(spec):
    return f"{spec.key}_absdiff.png"


def mask_file(spec):
    return f"{spec.key}_mask.png"


@contextmanager
def written_atomically(path):
    """Yield a hidden temporary path beside ``path`` to write; it is moved into place when
    the block succeeds and removed when it fails.  A write that left no file (Blender's
    render writer only prints its error) or found no room is a BakeError saying why."""
    path = pathlib.Path(path)
    partial = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        yield partial
        if not partial.is_file() or not partial.stat().st_size:
            raise BakeError("Could not write {name} in {folder}: {why}", name=path.name, folder=path.parent,
                            why=_why_not_written(path.parent))
    except OSError as error:
        partial.unlink(missing_ok=True)
        if error.errno == errno.ENOSPC:
            raise BakeError("Could not write {name}: no space left on the device of {folder}", name=path.name,
                            folder=path.parent) from None
        raise
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    os.replace(partial, path)


def _why_not_written(folder):
    free = shutil.disk_usage(folder).free
    if free < 1 << 20:
        return Message("no space left on its device ({free:,} bytes free)", free=free)
    return Message("nothing was written (see Blender's messages)")


def write_text(path, text):
    with written_atomically(path) as partial:
        partial.write_text(text + "\n", encoding='utf-8')


INCOMPLETE = ".incomplete"


def new_run_folder(directory):
    """Create the hidden ``directory/.compare-<date>-<time>[-n].incomplete`` that a run writes
    into (``finish_run_folder`` gives it its real name): a clear error if it cannot be written.
    A run that is killed leaves only a folder that says it is incomplete."""
    if not directory or (directory.startswith('//') and not bpy.data.filepath):
        raise BakeError("Choose an output folder (a relative '//' folder needs a saved file)")
    base = pathlib.Path(bpy.path.abspath(directory))
    stamp = datetime.datetime.now().strftime("compare-%Y%m%d-%H%M%S")
    try:
        base.mkdir(parents=True, exist_ok=True)
        for name in _names(stamp):
            if (base / name).exists():
                continue
            try:
                (base / f".{name}{INCOMPLETE}").mkdir()
                return base / f".{name}{INCOMPLETE}"
            except FileExistsError:
                continue
    except OSError as error:
        raise BakeError("Cannot write to the output folder {folder}: {why}", folder=base,
                        why=error.strerror or error) from None
    raise BakeError("Cannot find a new folder name in {folder}", folder=base)


def finish_run_folder(folder):
    """Give a finished run's folder its real name, ``compare-<date>-<time>[-n]``; returns it."""
    for name in _names(folder.name[1:-len(INCOMPLETE)]):   # another run may have taken it meanwhile
        target = folder.with_name(name)
        if not target.exists():
            os.rename(folder, target)
            return target
    raise BakeError("Cannot find a new folder name in {folder}", folder=folder.parent)


def _names(stamp):
    return [stamp if number == 1 else f"{stamp}-{number}" for number in range(1, 1000)]
