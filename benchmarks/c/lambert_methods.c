// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's three methods and FAST_RSQRT as plain C loops, for the compiled benchmark
// (benchmarks/compiled_bench.py): the same arithmetic, in the same order, as the numpy
// kernels of kernels/methods.py, with the same tables, hash and truncation (kernels/tables.py).
//
// Each function lights `count` vertices by one point light at `light` (x, y, z): per vertex
// r = light - p, rr = r . r, falloff = max(rr, FLT_MIN), and out = max(alpha, 0) / falloff,
// alpha the method's cosine between n and r.  Positions and normals are float32, either
// structure of arrays (`_soa`: x[count], y[count], z[count], the kernels' (3, N) layout) or
// array of structures (`_aos`: x, y, z per vertex, as the paper's C++ would likely have
// held them).  Table methods read `inverse_roots[size]` (1 / sqrt of the keys), hashed by
// index = int(key * m - offset), clipped to the table; `guard` is the kernel's own guard
// against a zero vector (ReferenceKernel.smallest, SqrtTableKernel.tiny,
// IntegratedKernel.smallest_component).

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    const float *inverse_roots;
    int32_t size;
    float m, offset;
    float guard;   // the kernel's own smallest length (REFERENCE, SQRT_TABLE) or component (INTEGRATED)
} table_t;

static inline float inverse_root(float key, const table_t *table)
{
    float scaled = key * table->m;
    scaled = scaled - table->offset;
    int32_t index = (int32_t)scaled;   // a C cast truncates toward zero: the paper's int()
    if (index < 0)
        index = 0;
    if (index > table->size - 1)
        index = table->size - 1;
    return table->inverse_roots[index];
}

static inline float fast_inverse_sqrt(float x)
{
    int32_t bits;
    memcpy(&bits, &x, sizeof bits);
    bits = 0x5F375A86 - (bits >> 1);   // Lomont's constant, as FastRsqrtKernel.MAGIC
    float y;
    memcpy(&y, &bits, sizeof y);
    float scratch = y * y;
    scratch = scratch * x;
    scratch = scratch * -0.5f;
    scratch = scratch + 1.5f;
    return y * scratch;
}

// std::max as a 2010 C++ programmer wrote it: fmaxf's NaN rules would cost a call or a blend
// (the inputs hold no NaN, so the results are numpy's np.maximum).
static inline float larger(float a, float b)
{
    return a > b ? a : b;
}

static inline float dot3(float ax, float ay, float az, float bx, float by, float bz)
{
    float sum = ax * bx;
    sum = sum + ay * by;
    return sum + az * bz;
}

static inline float clamped(float value, float falloff)
{
    value = value / falloff;
    return value > 0.0f ? value : 0.0f;
}

// Paper eq. 1: alpha = (n . r) / (sqrt(n . n) sqrt(r . r)).
static inline float reference(float nx, float ny, float nz, float rx, float ry, float rz, const table_t *table)
{
    float length_n = sqrtf(dot3(nx, ny, nz, nx, ny, nz)) + table->guard;
    float rr = dot3(rx, ry, rz, rx, ry, rz);
    float falloff = rr > FLT_MIN ? rr : FLT_MIN;
    float denominator = sqrtf(falloff) * length_n;
    return clamped(dot3(nx, ny, nz, rx, ry, rz) / denominator, falloff);
}

// Paper section II.A, eqs. 2-4: both vectors normalized with a root, then both roots from the table.
static inline float sqrt_table(float nx, float ny, float nz, float rx, float ry, float rz, const table_t *table)
{
    float length_n = sqrtf(dot3(nx, ny, nz, nx, ny, nz)) + table->guard;
    float ux = nx / length_n, uy = ny / length_n, uz = nz / length_n;
    float root_n = inverse_root(dot3(ux, uy, uz, ux, uy, uz), table);
    float rr = dot3(rx, ry, rz, rx, ry, rz);
    float falloff = rr > FLT_MIN ? rr : FLT_MIN;
    float length_r = sqrtf(falloff);
    float vx = rx / length_r, vy = ry / length_r, vz = rz / length_r;
    float root_r = inverse_root(dot3(vx, vy, vz, vx, vy, vz), table);
    float value = dot3(ux, uy, uz, vx, vy, vz);
    value = value * root_n;
    value = value * root_r;
    return clamped(value, falloff);
}

// Paper section II.B, eq. 5: r scaled by its largest component, one root from a table over [1, 3].
static inline float integrated(float nx, float ny, float nz, float rx, float ry, float rz, const table_t *table)
{
    float largest = larger(fabsf(rx), fabsf(ry));
    largest = larger(largest, fabsf(rz));
    largest = larger(largest, table->guard);
    float scale = 1.0f / largest;
    float rr = dot3(rx, ry, rz, rx, ry, rz);
    float falloff = rr > FLT_MIN ? rr : FLT_MIN;
    float key = scale * scale;
    key = key * rr;
    float value = dot3(nx, ny, nz, rx, ry, rz);
    value = value * scale;
    value = value * inverse_root(key, table);
    return clamped(value, falloff);
}

// Beyond the paper: eq. 1 with both reciprocal roots from the float bit trick and one Newton step.
static inline float fast_rsqrt(float nx, float ny, float nz, float rx, float ry, float rz, const table_t *table)
{
    (void)table;
    float root_n = fast_inverse_sqrt(dot3(nx, ny, nz, nx, ny, nz));
    float rr = dot3(rx, ry, rz, rx, ry, rz);
    float falloff = rr > FLT_MIN ? rr : FLT_MIN;
    float value = dot3(nx, ny, nz, rx, ry, rz);
    value = value * root_n;
    value = value * fast_inverse_sqrt(falloff);
    return clamped(value, falloff);
}

// One loop per layout; X, Y and Z index vertex i's three components.
#define LOOP(method, layout, X, Y, Z)                                                                  \
    void method##_##layout(int64_t count, const float *restrict p, const float *restrict n,             \
                           const float *light, const float *inverse_roots, int32_t size, float m,       \
                           float offset, float guard, float *restrict out)                              \
    {                                                                                                   \
        const table_t table = {inverse_roots, size, m, offset, guard};                                  \
        const float lx = light[0], ly = light[1], lz = light[2];                                        \
        for (int64_t i = 0; i < count; i++)                                                             \
            out[i] = method(n[X], n[Y], n[Z], lx - p[X], ly - p[Y], lz - p[Z], &table);                 \
    }

#define LOOPS(method) LOOP(method, soa, i, count + i, 2 * count + i) LOOP(method, aos, 3 * i, 3 * i + 1, 3 * i + 2)

LOOPS(reference)
LOOPS(sqrt_table)
LOOPS(integrated)
LOOPS(fast_rsqrt)
