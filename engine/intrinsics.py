"""Operations that keep a numba loop vectorisable: sqrt, floor and trunc as LLVM intrinsics,
max as a select, a logarithm from bit operations and a polynomial, and float/int bit casts.

numba lowers `math.sqrt` and `math.floor` to calls that keep LLVM's loop vectoriser away
(checked with LLVM's loop-vectorize remarks, numba 0.68); `llvm.sqrt` and `llvm.floor` are
the same correctly rounded operations, known to the vectoriser. The builtin `max` of two
floats lowers to a generic loop with a switch that the vectoriser refuses too: `maximum`
returns the same value as a select. numba here has no vector math library (SVML), so
`math.log` never vectorises: `log_approx` does, with a stated error.
"""

import math

from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


def _unary(name):
    @intrinsic
    def op(typingctx, x):
        if not isinstance(x, types.Float):
            return None
        sig = x(x)

        def codegen(context, builder, signature, args):
            if name == "llvm.sqrt" and getattr(context, "target_name", "cpu") == "cuda":
                # on a GPU (engine/gpu.py), libdevice's sqrt: correctly rounded as well, and
                # NVVM's acceptance of llvm.sqrt is not documented
                return context.get_function(math.sqrt, signature)(builder, args)
            fn = builder.module.declare_intrinsic(name, [args[0].type])
            return builder.call(fn, args)

        return sig, codegen

    return op


sqrt = _unary("llvm.sqrt")
floor = _unary("llvm.floor")
trunc = _unary("llvm.trunc")  # the integer part, as a float


@njit(cache=True, inline="always")
def maximum(a, b):
    """max(a, b) as Python returns it (b if b > a, else a; -0.0 and NaN included), as a select."""
    return b if b > a else a


@intrinsic
def float_bits(typingctx, x):
    """The 64 bits of a float64 as an int64 (a bit cast, no conversion)."""
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(x), codegen


@intrinsic
def bits_float(typingctx, i):
    """The float64 whose 64 bits are the int64 i."""
    if i != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(i), codegen


_LN2 = 0.6931471805599453
_SQRT2 = 1.4142135623730951
_MANTISSA = (1 << 52) - 1
_ONE_EXPONENT = 1023 << 52


@njit(cache=True, inline="always")
def log_approx(x):
    """log(x) for normal positive x, to a relative error below 1e-14 (plus 1e-16 absolute).

    x = m 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(z), z = (m - 1)/(m + 1),
    |z| < 0.172, summed to z^17 (the rest is below 2 |z|^19 / 19 < 4e-16 |log m|).
    """
    bits = float_bits(x)
    e = (bits >> 52) - 1023
    m = bits_float((bits & _MANTISSA) | _ONE_EXPONENT)
    big = m > _SQRT2
    m = 0.5 * m if big else m
    e = e + 1 if big else e
    z = (m - 1.0) / (m + 1.0)
    z2 = z * z
    series = 1.0 + z2 * (1.0 / 3.0 + z2 * (1.0 / 5.0 + z2 * (1.0 / 7.0 + z2 * (1.0 / 9.0 + z2 * (
        1.0 / 11.0 + z2 * (1.0 / 13.0 + z2 * (1.0 / 15.0 + z2 * (1.0 / 17.0))))))))
    return e * _LN2 + 2.0 * z * series
