# SPDX-License-Identifier: GPL-3.0-or-later
"""The kernels alone (numpy, no Blender data): methods against float64 ground truth."""

import math
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

from conftest import REPO
from oracle import table_bound
from lambert_bake.kernels import shading
from lambert_bake.kernels.geometry import WorldArrays
from lambert_bake.kernels.lights import Light
from lambert_bake.kernels.methods import METHODS, build_kernel, ground_truth_kernel
from lambert_bake.kernels.tables import SqrtTable
from lambert_bake.kernels.vectors import dot


def shade(positions, normals, lights, kernel, intensity=1.0, ambient=(0.0, 0.0, 0.0), out=None, **options):
    """World-space (3, N) positions and normals shaded by one ``Shader``."""
    return shading.Shader(kernel, lights, intensity, ambient, **options).shade(WorldArrays(positions, normals), out)

F32_SLACK = 2e-6  # absolute: a few float32 roundings of a cosine, which is at most 1


def random_unit(rng, count):
    v = rng.normal(size=(3, count))
    return v / np.linalg.norm(v, axis=0)


def independent_cosine(normals, r):
    """Eq. 1 in float64, written without the package, negative cosines kept."""
    n = normals.astype(np.float64)
    r = r.astype(np.float64)
    return np.einsum('ij,ij->j', n, r) / (np.linalg.norm(n, axis=0) * np.linalg.norm(r, axis=0))


def lit(cosine):
    return np.maximum(cosine, 0.0)


def kernel_cosines(kernel, normals, r):
    """A kernel's max(alpha, 0) for per-vertex light vectors ``r`` (3, N), without falloff,
    through its own interface."""
    count = normals.shape[1]
    workspace = shading.Workspace(count, kernel.dtype)
    vw, lw = workspace.vertex.head(count), workspace.positional.head(count)
    normals = normals.astype(kernel.dtype)
    r = r.astype(kernel.dtype)
    rr = dot(r, r, lw.rr)
    kernel.prepare(normals, vw)
    return kernel.lambert(normals, r, rr, None, vw, lw, vw.value).astype(np.float64)


@pytest.fixture
def vectors():
    rng = np.random.default_rng(20260101)
    normals = random_unit(rng, 200_000).astype(np.float32)
    positions = rng.uniform(-1.0, 1.0, size=(3, 200_000))
    lights = rng.uniform(-20.0, 20.0, size=(3, 200_000))
    return normals, (lights - positions).astype(np.float32)


def test_ground_truth_is_eq1(vectors):
    normals, r = vectors
    truth = kernel_cosines(ground_truth_kernel(), normals, r)
    np.testing.assert_allclose(truth, lit(independent_cosine(normals, r)), rtol=0, atol=1e-12)


def test_reference_float32_matches_ground_truth(vectors):
    normals, r = vectors
    got = kernel_cosines(build_kernel('REFERENCE'), normals, r)
    assert np.max(np.abs(got - lit(independent_cosine(normals, r)))) < F32_SLACK


@pytest.mark.parametrize('method', ['SQRT_TABLE', 'INTEGRATED'])
@pytest.mark.parametrize('rounding', ['TRUNCATE', 'NEAREST'])
def test_table_error_under_analytic_bound(vectors, method, rounding):
    normals, r = vectors
    truth = independent_cosine(normals, r)
    errors = []
    for size in (21, 201, 2001, 4, 1000, 1_000_001):
        got = kernel_cosines(build_kernel(method, size, rounding), normals, r)
        error = np.abs(got - lit(truth))
        bound = np.abs(truth) * table_bound(method, size, rounding) + F32_SLACK
        assert np.all(error <= bound), (size, float(np.max(error - bound)))
        errors.append(float(error.max()))
    if method == 'INTEGRATED' or rounding == 'TRUNCATE':
        assert errors[0] > errors[1] > errors[2], errors


def test_nearest_sqrt_table_is_exact_when_one_is_an_entry(vectors):
    """Unit vectors have key 1, an entry of every odd-sized table: rounding finds it."""
    normals, r = vectors
    got = kernel_cosines(build_kernel('SQRT_TABLE', 21, 'NEAREST'), normals, r)
    assert np.max(np.abs(got - lit(independent_cosine(normals, r)))) < F32_SLACK


def test_table_one_matches_paper_table_one():
    """Paper Table I: 1.0, 1.2, 1.4, 1.5, 1.7, i.e. roots of 1, 1.5, 2, 2.5, 3 truncated."""
    table = SqrtTable(5, 1.0)
    np.testing.assert_allclose(table.keys, [1.0, 1.5, 2.0, 2.5, 3.0])
    np.testing.assert_array_equal(np.floor(table.roots * 10) / 10, np.float32([1.0, 1.2, 1.4, 1.5, 1.7]))


@pytest.mark.parametrize('m', [10, 100, 1000])
def test_paper_hash_function(m):
    """f(h) = int(h * m), minus m for the integrated table: 2m + 1 entries over [1, 3]."""
    table = SqrtTable(2 * m + 1, 1.0)
    keys = np.linspace(1.0, 3.0, 10_007).astype(np.float32)
    out, index = np.empty_like(keys), np.empty(keys.shape, np.intp)
    got = table.inverse_root(keys, out, index)
    expected_index = (keys.astype(np.float64) * m).astype(np.int64) - m
    # float32 rounding of key * m may move a key that sits on an entry by one
    assert np.mean(index == expected_index) > 0.999
    np.testing.assert_allclose(got, 1.0 / np.sqrt(table.keys[index]), rtol=1e-6)


@pytest.mark.parametrize('size', [1, 0, -5, 1_000_002, 2.5, True, '21'])
def test_table_size_out_of_range(size):
    with pytest.raises(ValueError, match="[Tt]able size"):
        build_kernel('INTEGRATED', size)


@pytest.mark.parametrize('size', [2, 3, 1_000_001])
def test_table_size_limits_are_accepted(size, vectors):
    normals, r = vectors
    for method in ('SQRT_TABLE', 'INTEGRATED'):
        assert np.all(np.isfinite(kernel_cosines(build_kernel(method, size), normals[:, :1000], r[:, :1000])))


def test_registry_describes_every_method():
    assert list(METHODS) == ['REFERENCE', 'SQRT_TABLE', 'INTEGRATED', 'FAST_RSQRT']
    for method in METHODS.values():
        assert method.label and method.description and method.equation
        assert method.uses_table == (method.identifier in ('SQRT_TABLE', 'INTEGRATED'))


# --- the light model ---------------------------------------------------------------

def shade_points(lights, positions, normals, method='REFERENCE', **options):
    kernel = build_kernel(method) if method != 'TRUTH' else ground_truth_kernel()
    return shade(np.ascontiguousarray(positions.T, np.float32),
                         np.ascontiguousarray(normals.T, np.float32), lights, kernel, **options)


@pytest.fixture
def sphere_points():
    rng = np.random.default_rng(7)
    normals = random_unit(rng, 5000).T
    return normals * 1.0, normals


def test_sun(sphere_points):
    positions, normals = sphere_points
    sun = Light('Sun', 'SUN', (2.0, 1.0, 0.5), axes=np.diag([1.0, 1.0, 1.0]).tolist())
    rgb = shade_points([sun], positions, normals, 'TRUTH')
    cos = np.maximum(normals[:, 2], 0.0)
    np.testing.assert_allclose(rgb[:, :3], cos[:, None] * np.array([2.0, 1.0, 0.5]) / math.pi, atol=1e-12)
    np.testing.assert_array_equal(rgb[:, 3], 1.0)


def test_point_falloff(sphere_points):
    positions, normals = sphere_points
    location = np.array([3.0, -2.0, 4.0])
    light = Light('Point', 'POINT', (100.0, 100.0, 100.0), tuple(location))
    r = location - positions
    d2 = np.sum(r * r, axis=1)
    expected = 100.0 * np.maximum(np.sum(normals * r, axis=1), 0) / np.sqrt(d2) / (4 * math.pi ** 2 * d2)
    rgb = shade_points([light], positions, normals, 'TRUTH')
    np.testing.assert_allclose(rgb[:, 0], expected, rtol=1e-6, atol=1e-6)


def test_spot_cone_is_cycles_smoothstep():
    """Points on a plane below a spot: the mask of Cycles' spot_light_attenuation."""
    x = np.linspace(-3.0, 3.0, 601)
    positions = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    normals = np.tile([0.0, 0.0, 1.0], (len(x), 1))
    size, blend = 1.0, 0.4
    spot = Light('Spot', 'SPOT', (50.0, 50.0, 50.0), (0.0, 0.0, 4.0), spot_size=size, spot_blend=blend)
    rgb = shade_points([spot], positions, normals, 'TRUTH')
    r = np.array([0.0, 0.0, 4.0]) - positions
    d = np.linalg.norm(r, axis=1)
    cos_cone = 4.0 / d
    cos_half = math.cos(size / 2)
    t = np.clip((cos_cone - cos_half) / ((1 - cos_half) * blend), 0, 1)
    expected = 50.0 * (4.0 / d) / (4 * math.pi ** 2 * d * d) * t * t * (3 - 2 * t)
    # float32 positions move the steep cone edge a little: compare to the peak
    np.testing.assert_allclose(rgb[:, 0], expected, rtol=0, atol=1e-6 * expected.max())
    assert rgb[0, 0] == 0.0 and rgb[300, 0] > 0.0


def test_spot_non_uniform_scale_stretches_the_cone():
    positions = np.array([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    normals = np.tile([0.0, 0.0, 1.0], (2, 1))
    axes = np.diag([1.0, 2.0, 1.0])
    spot = Light('Spot', 'SPOT', (50.0,) * 3, (0.0, 0.0, 4.0), axes=axes.tolist(), spot_size=0.8, spot_blend=0.0)
    rgb = shade_points([spot], positions, normals, 'TRUTH')
    assert rgb[0, 0] == 0.0 and rgb[1, 0] > 0.0


def test_area_is_one_sided_point_with_emitter_cosine():
    positions = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 4.0]])
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    area = Light('Area', 'AREA', (10.0,) * 3, (0.0, 0.0, 2.0))   # faces -Z, down
    rgb = shade_points([area], positions, normals, 'TRUTH')
    assert rgb[0, 0] == pytest.approx(10.0 / (math.pi ** 2 * 4.0))
    d2 = 8.0
    cos = 2.0 / math.sqrt(d2)
    assert rgb[1, 0] == pytest.approx(10.0 * cos * cos / (math.pi ** 2 * d2))
    assert rgb[2, 0] == 0.0   # above the light, behind its emitting side


def test_lights_add_with_intensity_and_ambient(sphere_points):
    positions, normals = sphere_points
    a = Light('A', 'POINT', (80.0, 40.0, 20.0), (3.0, 0.0, 0.0))
    b = Light('B', 'SUN', (1.0, 2.0, 3.0), axes=np.eye(3).tolist())
    both = shade_points([a, b], positions, normals, 'TRUTH', intensity=2.5, ambient=(0.1, 0.2, 0.3))
    each = shade_points([a], positions, normals, 'TRUTH')[:, :3] + shade_points([b], positions, normals, 'TRUTH')[:, :3]
    np.testing.assert_allclose(both[:, :3], 2.5 * each + [0.1, 0.2, 0.3], rtol=1e-12)


@pytest.mark.parametrize('method', list(METHODS))
def test_backfacing_gives_zero_not_negative(method, sphere_points):
    positions, normals = sphere_points
    light = Light('Point', 'POINT', (100.0,) * 3, (0.0, 0.0, 5.0))
    rgb = shade_points([light], positions, normals, method)
    assert rgb[:, :3].min() == 0.0
    assert np.all(rgb[normals[:, 2] < -0.3, :3] == 0.0)


@pytest.mark.parametrize('method', list(METHODS))
def test_light_on_a_vertex_and_zero_normals_give_zero(method):
    positions = np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    lights = [Light(kind, kind, (100.0,) * 3, (1.0, 2.0, 3.0), spot_size=2.0) for kind in ('POINT', 'SPOT', 'AREA')]
    lights.append(Light('Sun', 'SUN', (5.0,) * 3, axes=np.diag([1.0, -1.0, -1.0]).tolist()))
    rgb = shade_points(lights, positions, normals, method)
    assert np.all(np.isfinite(rgb))
    assert np.all(rgb[:2, :3] == 0.0)    # the lights sit on vertex 0 (the sun is behind it); vertex 1 has no normal
    assert np.all(rgb[2, :3] > 0.0)


def test_non_finite_light_is_refused():
    with pytest.raises(ValueError, match="Light 'Bad': its colour and power is not finite"):
        Light('Bad', 'POINT', (float('nan'), 1.0, 1.0))
    with pytest.raises(ValueError, match="location is not finite"):
        Light('Bad', 'POINT', (1.0, 1.0, 1.0), (float('inf'), 0.0, 0.0))
    with pytest.raises(ValueError, match="spot size is not finite"):
        Light('Bad', 'SPOT', (1.0, 1.0, 1.0), spot_size=float('nan'))


# --- chunking and memory -----------------------------------------------------------

@pytest.mark.parametrize('method', list(METHODS))
def test_chunk_size_does_not_change_results(method, sphere_points):
    positions, normals = sphere_points
    lights = [Light('P', 'POINT', (90.0,) * 3, (2.0, 1.0, 3.0)), Light('S', 'SUN', (3.0,) * 3),
              Light('Spot', 'SPOT', (50.0,) * 3, (0.0, 0.0, 3.0), spot_size=1.5)]
    reference = shade_points(lights, positions, normals, method)
    for chunk_size in (1, 7, 1000, 4999, 100_000):
        again = shade_points(lights, positions, normals, method, chunk_size=chunk_size)
        np.testing.assert_array_equal(again, reference)


def test_temporary_memory_is_bounded_by_the_chunk():
    """Peak allocation beyond the output stays the same for 300k and 3M vertices."""
    peaks = []
    for count in (300_000, 3_000_000):
        positions = np.zeros((3, count), np.float32)
        normals = np.zeros((3, count), np.float32)
        normals[2] = 1.0
        out = np.empty((count, 4), np.float32)
        lights = [Light('P', 'POINT', (1.0,) * 3, (0.0, 0.0, 1.0)), Light('S', 'SUN', (1.0,) * 3)]
        kernel = build_kernel('SQRT_TABLE', 2001)
        tracemalloc.start()
        shade(positions, normals, lights, kernel, out=out)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    buffers = shading.Workspace(shading.DEFAULT_CHUNK_SIZE, np.float32).nbytes()
    constants = 8 * shading.DEFAULT_CHUNK_SIZE * 4  # the few chunk-sized constant buffers
    assert peaks[1] < buffers + constants + 2**20, (peaks, buffers)
    assert peaks[1] < peaks[0] + 2**16, peaks


def test_kernels_never_import_blender():
    code = ("import sys; sys.modules['bpy'] = None; sys.modules['mathutils'] = None; "
            f"sys.path.insert(0, {str(REPO)!r}); import kernels.methods; print(sorted(kernels.methods.METHODS))")
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert 'REFERENCE' in done.stdout


# --- FAST_RSQRT ----------------------------------------------------------------------

def first_guess_error_range(magic):
    """The relative error range of the bit-level first guess, derived on paper.

    For x = 2^e (1 + m), ``magic - (bits >> 1)`` decodes, times sqrt(x), to
      e even:                 g(m) = (3/4 + r/2 - m/4) sqrt(1 + m)
      e odd, m <= 2r:         g(m) = (1 + r - m/2) sqrt((1 + m) / 2)
      e odd, m >  2r:         g(m) = (2 + r - m/2) sqrt(2 (1 + m)) / 4
    where r is the magic number's mantissa field over 2^23.  Each piece is
    (a + b m) sqrt(1 + m) times a constant, whose extremes are at the ends or at
    m* = -(a + 2b) / (3b).
    """
    r = (magic & 0x7FFFFF) / 2 ** 23
    pieces = [(0.75 + r / 2, -0.25, 1.0, 0.0, 1.0),
              (1 + r, -0.5, 1 / math.sqrt(2), 0.0, 2 * r),
              (2 + r, -0.5, math.sqrt(2) / 4, 2 * r, 1.0)]
    values = []
    for a, b, factor, low, high in pieces:
        for m in (low, high, -(a + 2 * b) / (3 * b)):
            if low <= m <= high:
                values.append((a + b * m) * factor * math.sqrt(1 + m) - 1)
    return min(values), max(values)


def test_fast_rsqrt_error_is_under_its_analytic_bound():
    from lambert_bake.kernels.methods import FastRsqrtKernel, fast_inverse_sqrt
    low, high = first_guess_error_range(int(FastRsqrtKernel.MAGIC))
    assert -0.04 < low < 0 < high < 0.04
    # One Newton step: y1 sqrt(x) - 1 = -(e^2 / 2) (3 + e) for a first guess 1 + e.
    newton = max(e * e / 2 * (3 + e) for e in (low, high))
    bound = newton + 4 * np.finfo(np.float32).eps
    # Every float32 mantissa in [1, 4), so both exponent parities, and a spread of scales.
    mantissas = np.arange(2 ** 23, dtype=np.int64)
    x = np.concatenate([((127 << 23) | mantissas).astype(np.int32).view(np.float32),
                        ((128 << 23) | mantissas).astype(np.int32).view(np.float32),
                        np.float32([1e-30, 3e-7, 0.5, 1e10, 3e30])])
    y = fast_inverse_sqrt(x, np.empty_like(x), np.empty_like(x))
    error = np.abs(y.astype(np.float64) * np.sqrt(x.astype(np.float64)) - 1.0)
    assert error.max() <= bound, (error.max(), bound)
    assert error.max() > 0.9 * newton  # the bound is tight, not merely safe
    assert 0.0017 < newton < 0.0018  # Lomont's constant: 0.175 %


def test_fast_rsqrt_cosine_bound(vectors):
    normals, r = vectors
    from lambert_bake.kernels.methods import FastRsqrtKernel
    low, high = first_guess_error_range(int(FastRsqrtKernel.MAGIC))
    each = max(e * e / 2 * (3 + e) for e in (low, high)) + 4 * np.finfo(np.float32).eps
    truth = independent_cosine(normals, r)
    got = kernel_cosines(build_kernel('FAST_RSQRT'), normals, r)
    # Two reciprocal roots, each low by at most ``each``.
    assert np.all(np.abs(got - lit(truth)) <= np.abs(truth) * (2 * each + each * each) + F32_SLACK)
    zero = kernel_cosines(build_kernel('FAST_RSQRT'), np.zeros((3, 4), np.float32), r[:, :4])
    np.testing.assert_array_equal(zero, 0.0)


def test_fast_rsqrt_is_float32_only():
    with pytest.raises(ValueError, match="float32"):
        build_kernel('FAST_RSQRT', dtype=np.float64)


# --- threads -------------------------------------------------------------------------

@pytest.mark.parametrize('method', list(METHODS))
def test_threads_and_chunks_do_not_change_a_bit(method, sphere_points):
    from lambert_bake.kernels.geometry import MeshPiece, MeshPieces
    positions, normals = sphere_points
    lights = [Light('P', 'POINT', (90.0,) * 3, (2.0, 1.0, 3.0)), Light('S', 'SUN', (3.0,) * 3),
              Light('Spot', 'SPOT', (50.0,) * 3, (0.0, 0.0, 3.0), spot_size=1.5),
              Light('A', 'AREA', (40.0,) * 3, (0.0, 2.0, 2.0))]
    matrix = np.diag([2.0, 1.0, 0.5, 1.0])
    matrix[:3, 3] = (0.5, -1.0, 2.0)
    halves = [MeshPiece(positions[part].astype(np.float32), normals[part].astype(np.float32), matrix)
              for part in (slice(0, 1234), slice(1234, None))]
    kernel = build_kernel(method, 201)
    reference = shading.Shader(kernel, lights, 1.5, (0.1, 0.0, 0.2), chunk_size=100_000).shade(MeshPieces(halves))
    for chunk_size, threads in ((1, 2), (7, 1), (97, 3), (1000, 2), (4999, 1), (1234, 0)):
        shader = shading.Shader(kernel, lights, 1.5, (0.1, 0.0, 0.2), chunk_size=chunk_size, threads=threads)
        np.testing.assert_array_equal(shader.shade(MeshPieces(halves)), reference)


def test_method_specs_parse():
    from lambert_bake.kernels.methods import MethodSpec, parse_method_specs
    assert parse_method_specs("REFERENCE, integrated:21,SQRT_TABLE:201:nearest,FAST_RSQRT,INTEGRATED") == [
        MethodSpec('REFERENCE'), MethodSpec('INTEGRATED', 21), MethodSpec('SQRT_TABLE', 201, 'NEAREST'),
        MethodSpec('FAST_RSQRT'), MethodSpec('INTEGRATED', 2001)]
    for bad, message in (("REFERENCE:21", "has no table"), ("INTEGRATED:x", "must be an integer"),
                         ("INTEGRATED:1", "out of range"), ("INTEGRATED:21:ROUND", "Rounding must be"),
                         ("REFERENCE,,INTEGRATED", "Bad method spec"), ("A:1:2:3", "Bad method spec"),
                         ("WHAT", "Unknown method")):
        with pytest.raises(ValueError, match=message):
            parse_method_specs(bad)
