"""Counter-based random numbers: Philox4x32-10 (Salmon et al., SC'11).

Every random number of a run is a pure function of (seed, purpose, step, index, draw):
the key is (seed, purpose), the counter is (index, step, draw, 0). Nothing is carried
between calls, so a run's output does not depend on how many threads draw the numbers
or in which order, and a resumed run continues the same stream without saving any
generator state.

``index`` is a cell, particle or body number; ``draw`` counts the 4-word blocks that one
(purpose, step, index) consumes (rejection samplers walk it upwards).
"""

import math

import numpy as np
from numba import njit, uint32, uint64

from .intrinsics import log_approx, maximum, sqrt

# Purposes: one key per use, so that no two uses ever share a counter.
GRID_SHIFT = 1
ROTATION_AXIS = 2
THERMOSTAT = 3
WALL_GHOSTS = 4
BODY_GHOSTS = 5
INITIAL_FLUID = 6
INITIAL_BODIES = 7

_M0 = uint64(0xD2511F53)
_M1 = uint64(0xCD9E8D57)
_W0 = uint32(0x9E3779B9)
_W1 = uint32(0xBB67AE85)
_LO = uint64(0xFFFFFFFF)
_S32 = uint64(32)


@njit(cache=True, inline="always")
def philox4x32(c0, c1, c2, c3, k0, k1):
    """Ten Philox rounds on the 128-bit counter (c0..c3) under the 64-bit key (k0, k1)."""
    c0 = uint32(c0)
    c1 = uint32(c1)
    c2 = uint32(c2)
    c3 = uint32(c3)
    k0 = uint32(k0)
    k1 = uint32(k1)
    for _ in range(10):
        p0 = _M0 * uint64(c0)
        p1 = _M1 * uint64(c2)
        hi0 = uint32(p0 >> _S32)
        lo0 = uint32(p0 & _LO)
        hi1 = uint32(p1 >> _S32)
        lo1 = uint32(p1 & _LO)
        c0 = hi1 ^ c1 ^ k0
        c1 = lo1
        c2 = hi0 ^ c3 ^ k1
        c3 = lo0
        k0 = uint32(k0 + _W0)
        k1 = uint32(k1 + _W1)
    return c0, c1, c2, c3


# --- Blocks drawn ahead, in vector loops -----------------------------------------------------
#
# A sampler that walks its draws one after another (ghost particles, rejection samplers)
# waits ~16 ns for each Philox block: its ten rounds are a chain of dependent multiplies.
# Drawn ahead for many counters at once, in a loop that LLVM vectorises, a block costs
# ~3 ns. The sampler then reads the same words from the batch: same numbers, same run.

BATCH = 1024  # blocks of one batch; word m of block k lives at words[m * BATCH + k]


@njit(cache=True, error_model="numpy")
def blocks_at(words, seed, purpose, step, index, draw, n):
    """The blocks at counters (index[k], step, draw[k], 0), k < n <= BATCH, into `words`."""
    for kk in range(uint64(0), uint64(n)):
        k = np.int64(kk)
        r0, r1, r2, r3 = philox4x32(index[k], step, draw[k], 0, seed, purpose)
        words[k] = r0
        words[BATCH + k] = r1
        words[2 * BATCH + k] = r2
        words[3 * BATCH + k] = r3


@njit(cache=True, inline="always")
def block_words(words, k):
    """The four words of block k of a batch."""
    return words[k], words[BATCH + k], words[2 * BATCH + k], words[3 * BATCH + k]


_TWO_M53 = 1.0 / 9007199254740992.0  # 2**-53


@njit(cache=True, inline="always")
def unit_from_words(a, b):
    """Two 32-bit words -> a double in [0, 1) with 53 random bits."""
    return (float(a >> uint32(5)) * 67108864.0 + float(b >> uint32(6))) * _TWO_M53


_TWO_M32 = 1.0 / 4294967296.0  # 2**-32


@njit(cache=True, inline="always")
def uniform4(seed, purpose, step, index, draw):
    """Four independent uniform numbers in (0, 1) with 32-bit resolution: one Philox block.

    For draws where 2**-32 resolution is plenty (ghost particles, thermostat attempts) this
    costs half of two uniform2 calls.
    """
    r0, r1, r2, r3 = philox4x32(index, step, draw, 0, seed, purpose)
    return ((float(r0) + 0.5) * _TWO_M32, (float(r1) + 0.5) * _TWO_M32,
            (float(r2) + 0.5) * _TWO_M32, (float(r3) + 0.5) * _TWO_M32)


@njit(cache=True, inline="always")
def words4(seed, purpose, step, index, draw):
    """The four 32-bit words of one Philox block at counter (index, step, draw, 0)."""
    return philox4x32(index, step, draw, 0, seed, purpose)


@njit(cache=True, inline="always")
def unit_from_word(word):
    """A uniform number in (0, 1) from one 32-bit word."""
    return (float(word) + 0.5) * _TWO_M32


# --- Normal numbers: the ziggurat (Marsaglia & Tsang, J. Stat. Softw. 5, 8 (2000)) ---------
#
# 256 layers of equal area v under f(x) = exp(-x^2/2): layer i spans [0, X[i]) in x and
# [F[i], F[i+1]] in height (layer 0 is the base strip with the tail beyond R). One 32-bit
# word gives the layer (8 bits), the sign (1 bit) and a uniform in the layer (23 bits), as
# numpy's float32 ziggurat lays them out; the layer and the value use disjoint bits (the
# original's overlap is the defect Doornik (2005) found). About 98.8 % of draws return from
# the first comparison, with no transcendental function: 3x cheaper than Box-Muller here.
# The rest (wedges, tail) draw further words from the counters (index, step, draw,
# 1 + slot + 4 attempt), disjoint from every regular block (whose fourth counter word is 0).

ZIGGURAT_LAYERS = 256
_ZIG_R = 3.6541528853610088  # right edge of layer 1 = start of the tail
_ZIG_V = 4.92867323399e-3  # area of every layer


def _ziggurat_tables():
    x = np.zeros(ZIGGURAT_LAYERS + 1)
    x[0] = _ZIG_V / math.exp(-0.5 * _ZIG_R * _ZIG_R)
    x[1] = _ZIG_R
    for i in range(1, ZIGGURAT_LAYERS - 1):
        x[i + 1] = math.sqrt(-2.0 * math.log(_ZIG_V / x[i] + math.exp(-0.5 * x[i] * x[i])))
    return x, np.exp(-0.5 * x * x)


ZIG_X, ZIG_F = _ziggurat_tables()
_TWO_M23 = 1.0 / 8388608.0


@njit(cache=True)
def _normal_beyond_rectangle(word, seed, purpose, step, index, draw, slot):
    """The ziggurat's rare branch: wedge test or tail, new words until a draw is accepted."""
    attempt = 0
    while True:
        i = word & uint32(255)
        x = float(word >> uint32(9)) * _TWO_M23 * ZIG_X[i]
        negative = (word >> uint32(8)) & uint32(1)
        if x < ZIG_X[i + 1]:
            return -x if negative else x
        r0, r1, r2, _ = philox4x32(index, step, draw, 1 + slot + 4 * attempt, seed, purpose)
        attempt += 1
        if i == 0:
            while True:  # Marsaglia's tail beyond R: sampled within the tail, never restarted
                a = -math.log(unit_from_word(r1)) / _ZIG_R
                b = -math.log(unit_from_word(r2))
                if b + b > a * a:
                    return -(_ZIG_R + a) if negative else _ZIG_R + a
                r0, r1, r2, _ = philox4x32(index, step, draw, 1 + slot + 4 * attempt, seed, purpose)
                attempt += 1
        y = ZIG_F[i] + unit_from_word(r1) * (ZIG_F[i + 1] - ZIG_F[i])
        if y < math.exp(-0.5 * x * x):
            return -x if negative else x
        word = r0


@njit(cache=True, inline="always")
def normal_rectangle(word):
    """The ziggurat's common case (98.8 %): (x, True) if `word` falls inside its layer's
    rectangle, else (anything, False) and `normal_from_word` finishes the draw."""
    i = word & uint32(255)
    x = float(word >> uint32(9)) * _TWO_M23 * ZIG_X[i]
    ok = x < ZIG_X[i + 1]
    if (word >> uint32(8)) & uint32(1):
        x = -x
    return x, ok


@njit(cache=True, inline="always")
def normal_from_word(word, seed, purpose, step, index, draw, slot):
    """A standard normal number from `word`, word `slot` (0-3) of the block at
    (seed, purpose, step, index, draw): the block's key, for the rare extra draws."""
    i = word & uint32(255)
    x = float(word >> uint32(9)) * _TWO_M23 * ZIG_X[i]
    if x < ZIG_X[i + 1]:
        return -x if (word >> uint32(8)) & uint32(1) else x
    return _normal_beyond_rectangle(word, seed, purpose, step, index, draw, slot)


@njit(cache=True, inline="always")
def box_muller(u1, u2):
    """Two independent standard normals from two uniforms in (0, 1)."""
    radius = math.sqrt(-2.0 * math.log(u1))
    angle = 2.0 * math.pi * u2
    return radius * math.cos(angle), radius * math.sin(angle)


@njit(cache=True, inline="always")
def uniform2(seed, purpose, step, index, draw):
    """Two independent uniform numbers in [0, 1)."""
    r0, r1, r2, r3 = philox4x32(index, step, draw, 0, seed, purpose)
    return unit_from_words(r0, r1), unit_from_words(r2, r3)


@njit(cache=True, inline="always")
def normal2(seed, purpose, step, index, draw):
    """Two independent standard normal numbers (Box-Muller)."""
    u1, u2 = uniform2(seed, purpose, step, index, draw)
    radius = math.sqrt(-2.0 * math.log(1.0 - u1))  # 1 - u1 lies in (0, 1]
    angle = 2.0 * math.pi * u2
    return radius * math.cos(angle), radius * math.sin(angle)


@njit(cache=True, inline="always")
def sphere_point_try(a, b):
    """Marsaglia's (1972) direction from two words, without trigonometric functions.

    (u1, u2) uniform in the square [-1, 1]^2 is kept if it falls inside the unit disc
    (s = u1^2 + u2^2 < 1, probability pi/4); then (2 u1 sqrt(1 - s), 2 u2 sqrt(1 - s), 1 - 2 s)
    is uniform on the sphere. Returns (n0, n1, n2, accepted).
    """
    u1 = 2.0 * unit_from_word(a) - 1.0
    u2 = 2.0 * unit_from_word(b) - 1.0
    s = u1 * u1 + u2 * u2
    root = 2.0 * sqrt(maximum(1.0 - s, 0.0))
    return u1 * root, u2 * root, 1.0 - 2.0 * s, s < 1.0


@njit(cache=True)
def unit_vector(seed, purpose, step, index, draw):
    """A direction drawn uniformly on the unit sphere (Marsaglia 1972).

    Each Philox block gives two tries (words 0-1, then 2-3) at counters draw, draw + 1, ...;
    `unit_vector_two_blocks` is the vectorisable part: the same value whenever it accepts.
    """
    while True:
        r0, r1, r2, r3 = philox4x32(index, step, draw, 0, seed, purpose)
        n0, n1, n2, ok = sphere_point_try(r0, r1)
        if ok:
            return n0, n1, n2
        n0, n1, n2, ok = sphere_point_try(r2, r3)
        if ok:
            return n0, n1, n2
        draw += 1


@njit(cache=True, inline="always")
def _pick(ok, a, b):
    return (a[0] if ok else b[0]), (a[1] if ok else b[1]), (a[2] if ok else b[2])


@njit(cache=True, inline="always")
def unit_vector_two_blocks(seed, purpose, step, index):
    """`unit_vector(..., draw=0)` from its first two blocks (four tries), branch-free;
    accepted is False (probability (1 - pi/4)^4 = 0.2 %) when it needs more blocks."""
    r0, r1, r2, r3 = philox4x32(index, step, 0, 0, seed, purpose)
    q0, q1, q2, q3 = philox4x32(index, step, 1, 0, seed, purpose)
    a0, a1, a2, ok_a = sphere_point_try(r0, r1)
    b0, b1, b2, ok_b = sphere_point_try(r2, r3)
    c0, c1, c2, ok_c = sphere_point_try(q0, q1)
    e0, e1, e2, ok_e = sphere_point_try(q2, q3)
    c = _pick(ok_c, (c0, c1, c2), (e0, e1, e2))
    b = _pick(ok_b, (b0, b1, b2), c)
    a = _pick(ok_a, (a0, a1, a2), b)
    return a[0], a[1], a[2], ok_a | ok_b | ok_c | ok_e


@njit(cache=True)
def gamma(shape, seed, purpose, step, index, first_draw):
    """A Gamma(shape, scale 1) number by Marsaglia & Tsang (2000).

    Each rejection attempt takes one Philox block (a ziggurat normal from the first word,
    the acceptance uniform from the third) at counters first_draw, first_draw + 1, ...;
    shapes below 1 use the boost Gamma(shape + 1) * U**(1/shape) with U from the fourth word
    of the first block.
    """
    boost_u = -1.0
    if shape < 1.0:
        shape += 1.0
        boost_u = 0.0  # filled from the first attempt's block
    d = shape - 1.0 / 3.0
    c = 1.0 / math.sqrt(9.0 * d)
    draw = first_draw
    while True:
        w0, _, w2, w3 = words4(seed, purpose, step, index, draw)
        if boost_u == 0.0:
            boost_u = unit_from_word(w3)
        x = normal_from_word(w0, seed, purpose, step, index, draw, 0)
        u3 = unit_from_word(w2)
        draw += 1
        t = 1.0 + c * x
        if t <= 0.0:
            continue
        v = t * t * t
        # the squeeze accepts ~90 % without a logarithm; it lies inside the exact region
        if u3 < 1.0 - GAMMA_SQUEEZE * (x * x) * (x * x) or \
                math.log(u3) < 0.5 * x * x + d - d * v + d * math.log(v):
            if boost_u > 0.0:
                return d * v * boost_u ** (1.0 / (shape - 1.0))
            return d * v


GAMMA_SQUEEZE = 0.0331  # Marsaglia & Tsang's squeeze: accept if u < 1 - 0.0331 x^4


@njit(cache=True, inline="always")
def gamma_first_try(shape, w0, w2):
    """`gamma(shape >= 1, ...)` from its first block's words 0 and 2, vectorisable:
    (value, True) if the first attempt is accepted (the value `gamma` returns then, up to
    rounding), (anything, False) if the ziggurat's rectangle missed, the attempt is rejected,
    or the logarithmic test is too close to call with `log_approx`'s error bound."""
    d = shape - 1.0 / 3.0
    c = 1.0 / sqrt(9.0 * d)
    x, ok = normal_rectangle(w0)
    u = unit_from_word(w2)
    t = 1.0 + c * x
    ok = ok & (t > 1e-100)  # (a v below the normal range would defeat log_approx)
    t = t if ok else 1.0
    v = t * t * t
    x2 = x * x
    squeeze = u < 1.0 - GAMMA_SQUEEZE * x2 * x2
    lhs = log_approx(u)
    log_v = log_approx(v)
    rhs = 0.5 * x2 + d - d * v + d * log_v
    tolerance = 1e-12 * (1.0 + abs(lhs) + 0.5 * x2 + d * (1.0 + v + abs(log_v)))
    return d * v, ok & (squeeze | (lhs < rhs - tolerance))


@njit(cache=True, inline="always")
def poisson_from_uniform(u, mean, exp_minus_mean):
    """Inversion of the Poisson(mean) distribution at the uniform u, given exp(-mean).

    Exact for means up to ~700 (beyond, exp(-mean) underflows): the walk stops at 1000, or in
    the tail once a term falls below 1e-300 (past the mode: below it the terms grow).
    """
    k = 0
    prob = exp_minus_mean
    cum = exp_minus_mean
    while u > cum and k < 1000:
        k += 1
        prob *= mean / k
        cum += prob
        if prob < 1e-300 and k > mean:  # past any double's resolution of the tail
            break
    return k


POISSON_MEAN_MAX = 700.0  # the inversion's means: exp(-mean) underflows near 745


@njit(cache=True)
def poisson(mean, seed, purpose, step, index, first_draw):
    """A Poisson(mean) count by sequential inversion (fine for means of order 10).

    Returns (count, next_draw): the caller continues its own draws from next_draw.
    """
    u, _ = uniform2(seed, purpose, step, index, first_draw)
    return poisson_from_uniform(u, mean, math.exp(-mean)), first_draw + 1


@njit(cache=True)
def philox_block(c0, c1, c2, c3, k0, k1):
    """Array form of one Philox block, for tests against known-answer vectors."""
    out = np.empty(4, dtype=np.uint32)
    r0, r1, r2, r3 = philox4x32(c0, c1, c2, c3, k0, k1)
    out[0] = r0
    out[1] = r1
    out[2] = r2
    out[3] = r3
    return out
