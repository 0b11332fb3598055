# SPDX-License-Identifier: GPL-3.0-or-later
"""Kernel throughput, the numpy floor, and per-pass profiles (numpy only, no Blender).

Every figure is a median over rounds in which each configuration runs once in turn
(``kernels.benchmark.round_robin``, which ``lambert_bake bench`` uses too).
"""

import collections
import linecache
import sys
import time

import numpy as np

from lambert_bake.kernels import geometry, lights, methods, shading, tables, vectors
from lambert_bake.kernels.benchmark import random_lights, random_vertices, round_robin_medians
from lambert_bake.kernels.methods import MethodSpec
from lambert_bake.kernels.shading import DEFAULT_CHUNK_SIZE, Shader, available_threads

SPECS = methods.benchmark_comparison()
LIGHT_COUNTS = (1, 4, 16)
KINDS = ('POINT', 'SUN')


class Floor:
    """The least a kernel can do: read positions and normals, write RGBA float32, chunk by chunk."""

    def __init__(self, threads=1, chunk_size=DEFAULT_CHUNK_SIZE):
        self.threads, self.chunk_size = threads, chunk_size

    def shade(self, source, out):
        positions, normals = source.positions, source.normals
        starts = list(range(0, source.size, self.chunk_size))

        def run(part):
            for start in part:
                stop = min(start + self.chunk_size, source.size)
                for channel in range(3):
                    np.add(positions[channel, start:stop], normals[channel, start:stop], out=out[start:stop, channel])
                out[start:stop, 3] = 1.0
        if self.threads <= 1:
            run(starts)
            return out
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(self.threads) as pool:
            for future in [pool.submit(run, starts[number::self.threads]) for number in range(self.threads)]:
                future.result()
        return out


def kernel_figures(count, rounds, progress=print):
    source = geometry.WorldArrays(*random_vertices(count))
    out = np.empty((count, 4), np.float32)
    every = available_threads()
    thread_counts = sorted({1, every})
    rows = []
    for kind in KINDS:
        for light_count in LIGHT_COUNTS:
            scene_lights = random_lights(kind, light_count)
            runs = {('FLOOR', threads): (lambda floor=Floor(threads): floor.shade(source, out))
                    for threads in thread_counts}
            for spec in SPECS:
                for threads in thread_counts:
                    shader = Shader(spec.build(), scene_lights, threads=threads)
                    runs[(spec.label, threads)] = lambda shader=shader: shader.shade(source, out)
            seconds = round_robin_medians(runs, rounds)
            for spec in SPECS:
                for threads in thread_counts:
                    rows.append(_row(spec, kind, light_count, threads, count, seconds))
            progress(f"  kernels: {light_count} {kind.lower()} light(s) done")
    return rows


def _row(spec, kind, light_count, threads, count, seconds):
    time_s = seconds[(spec.label, threads)]
    floor_s = seconds[('FLOOR', threads)]
    single = seconds[(spec.label, 1)]
    return {'method': spec.label, 'kind': kind, 'lights': light_count, 'threads': threads,
            'ms': time_s * 1000.0, 'mvl_per_s': count * light_count / time_s / 1e6,
            'floor_ms': floor_s * 1000.0, 'times_floor': time_s / floor_s,
            'thread_speedup': single / time_s}


class PassProfile:
    """Time every numpy call the kernels make, by source line.

    The kernel modules reach numpy through their module-level ``np``; for the duration
    it is replaced by a proxy that times each call and charges it to the calling line.
    """

    MODULES = (methods, lights, tables, vectors, shading, geometry)

    def __init__(self):
        self.seconds = collections.defaultdict(float)

    def __enter__(self):
        proxy = _TimingNumpy(self)
        for module in self.MODULES:
            module.np = proxy
        return self

    def __exit__(self, *exc):
        for module in self.MODULES:
            module.np = np

    def lines(self, total_seconds, elements, runs):
        """One row per charged source line, slowest first, then the rest: Python and assignments."""
        rows = []
        for (filename, line, function), spent in sorted(self.seconds.items(), key=lambda item: -item[1]):
            rows.append(self._row(function, linecache.getline(filename, line).strip(), spent, total_seconds,
                                  elements, runs))
        rest = total_seconds - sum(self.seconds.values())
        rows.append(self._row('', '(everything else: Python, slicing, assignments)', rest, total_seconds,
                              elements, runs))
        return rows

    @staticmethod
    def _row(function, source, spent, total_seconds, elements, runs):
        return {'function': function, 'line': source, 'ms': spent * 1000.0 / runs, 'share': spent / total_seconds,
                'ns_per_element': spent / (elements * runs) * 1e9}


class _TimingNumpy:
    def __init__(self, profile):
        self._profile = profile

    def __getattr__(self, name):
        attribute = getattr(np, name)
        if not callable(attribute) or isinstance(attribute, type):
            return attribute
        profile = self._profile

        def timed(*args, **kwargs):
            start = time.perf_counter()
            result = attribute(*args, **kwargs)
            caller = sys._getframe(1)
            # Charge a helper's work (vectors.dot) to the line that called the helper.
            while caller.f_code.co_filename == vectors.__file__:
                caller = caller.f_back
            key = (caller.f_code.co_filename, caller.f_lineno, caller.f_code.co_name)
            profile.seconds[key] += time.perf_counter() - start
            return result
        return timed


def pass_profiles(count, repeats=5):
    """Per-pass profile of each method with one point light and one thread."""
    source = geometry.WorldArrays(*random_vertices(count))
    out = np.empty((count, 4), np.float32)
    profiles = {}
    for spec in (MethodSpec('REFERENCE'), MethodSpec('SQRT_TABLE', 2001), MethodSpec('INTEGRATED', 2001),
                 MethodSpec('FAST_RSQRT')):
        shader = Shader(spec.build(), random_lights('POINT', 1))
        shader.shade(source, out)
        with PassProfile() as profile:
            start = time.perf_counter()
            for _ in range(repeats):
                shader.shade(source, out)
            total = time.perf_counter() - start
        profiles[spec.label] = {'total_ms': total * 1000.0 / repeats,
                                'lines': profile.lines(total, count, repeats)}
    return profiles
