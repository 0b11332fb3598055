# SPDX-License-Identifier: GPL-3.0-or-later
"""Kernel timing, shared by the performance run (``benchmarks/``) and ``lambert_bake bench``:
synthetic vertices and lights, and a round-robin timer.  See docs/design.md."""

import statistics
import time

import numpy as np

from .geometry import WorldArrays
from .lights import Light
from .shading import Shader


def random_vertices(count, seed=1):
    """``count`` points in the cube [-1, 1]^3 with random unit normals, (3, N) float32 each."""
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(3, count))
    normals /= np.linalg.norm(normals, axis=0)
    positions = rng.uniform(-1.0, 1.0, size=(3, count))
    return positions.astype(np.float32), normals.astype(np.float32)


def random_lights(kind, count, seed=2):
    """``count`` suns in random directions, or point lights in the cube [-4, 4]^3."""
    rng = np.random.default_rng(seed)
    result = []
    for number in range(count):
        if kind == 'SUN':
            axis = rng.normal(size=3)
            frame = np.linalg.qr(np.column_stack([rng.normal(size=3), rng.normal(size=3), axis]))[0]
            result.append(Light(f"Sun {number}", 'SUN', (2.0, 2.0, 2.0), axes=tuple(map(tuple, frame))))
        else:
            result.append(Light(f"Point {number}", 'POINT', (100.0, 90.0, 80.0), tuple(rng.uniform(-4, 4, 3))))
    return result


def round_robin(runs, rounds):
    """{key: [seconds of each round]} for ``runs`` {key: callable}: one warm-up call each,
    then each called once per round, in turn."""
    for function in runs.values():
        function()
    times = {key: [] for key in runs}
    for _ in range(rounds):
        for key, function in runs.items():
            start = time.perf_counter()
            function()
            times[key].append(time.perf_counter() - start)
    return times


def round_robin_medians(runs, rounds):
    """{key: median seconds} of ``round_robin``."""
    return {key: statistics.median(values) for key, values in round_robin(runs, rounds).items()}


def kernel_throughput(specs, vertices, lights, threads=1, rounds=5):
    """Each method's median time and million vertex-lights per second on ``vertices`` random
    vertices lit by ``lights`` random point lights."""
    source = WorldArrays(*random_vertices(vertices))
    scene_lights = random_lights('POINT', lights)
    out = np.empty((vertices, 4), np.float32)
    shaders = {spec.label: Shader(spec.build(), scene_lights, threads=threads) for spec in specs}
    seconds = round_robin_medians({label: (lambda shader=shader: shader.shade(source, out))
                           for label, shader in shaders.items()}, rounds)
    return [{'method': label, 'median_ms': seconds[label] * 1000.0,
             'mvl_per_s': vertices * lights / seconds[label] / 1e6} for label in shaders]
