"""Elementary functions that the compiler can vectorise (SIMD) inside compiled loops.

``math.atan``, ``math.sin`` … compile to calls of the C library, one point at a time: a loop
over points that contains them is never vectorised, and in the Magic Formula they are most of
the cost (≈ 55 calls of ≈ 11 ns per evaluation, ADR 0022). The functions here are written in
arithmetic, comparisons and bit operations only, so that LLVM's loop vectoriser turns a loop
over tires or vehicles into SIMD code (8 doubles per AVX-512 instruction).

Method (each function's docstring gives its reduction and series):

* range reduction by exact steps (Cody & Waite 1980, "Software Manual for the Elementary
  Functions", ch. 4: the constant split in a head with trailing zero bits, whose products with
  small integers are exact, and a tail);
* Taylor series of the reduced argument, summed by Horner's rule, with enough terms that the
  first one left out is below 2⁻⁵⁶ of the result;
* powers of two and exponent extraction by reinterpreting the bits of an IEEE 754 double
  (:func:`_f64_from_i64`, :func:`_i64_from_f64`).

Accuracy (``tests/test_vmath.py``, against the C library over wide ranges): relative error
≤ 4e-16 for :func:`atan`, :func:`sin`, :func:`cos` (|x| < 1e5), :func:`exp`, :func:`log`;
≤ 2e-15 for :func:`tan`; :func:`pow_pos` ≤ 4e-16 · (1 + |y ln x|).
Special values follow IEEE 754 / C99: NaN in, NaN out; ``exp`` overflows to ``inf`` above
709.78 and underflows to 0; ``log(0) = -inf``, ``log(x < 0) = NaN``, ``log(inf) = inf``.
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext

import llvmlite.binding as llvm
from llvmlite import ir
from numba import njit, types
from numba.core.compiler import CompilerBase, DefaultPassBuilder
from numba.extending import intrinsic

from sim import jit_runtime  # noqa: F401  (before the first @njit: the cache folder)

#: Compiler flags of every function here and of the loops that use them: none. Plain IEEE
#: arithmetic (no fused multiply-add, no reassociation) gives the same bits in a SIMD lane and
#: in the scalar remainder of a loop, so an individual's result does not depend on where it
#: sits in a batch (``tests/test_evaluate.py`` asserts this bit for bit).
FASTMATH: set[str] = set()


#: LLVM's loop vectoriser gives up on a loop that would need more than 8 run-time overlap
#: checks (its ``-runtime-memory-check-threshold``). A loop over the lanes of a chunk of
#: vehicles writes many rows of one 2-D array (``F[j, lane]`` for several states ``j``);
#: rows of one array never overlap, but LLVM cannot prove it for a row length known only at
#: run time, and checks them once per loop call (a few hundred comparisons, against a loop
#: body of ~100 ns per lane). Set once, when this module is first imported, i.e. before any
#: kernel that uses it compiles (ADR 0022).
MEMORY_CHECK_THRESHOLD = 1000
for _option in (
    "runtime-memory-check-threshold",
    "vectorize-memory-check-threshold",
    "memory-check-merge-threshold",
):
    llvm.set_option("", f"-{_option}={MEMORY_CHECK_THRESHOLD}")


class NoAliasCompiler(CompilerBase):
    """numba's pipeline, compiling the array arguments as non-overlapping (LLVM ``noalias``).

    For loops that read many arrays and write others (the Magic Formula reads 164 coefficient
    rows): LLVM then needs no run-time overlap checks to vectorise them, and without it gives
    up beyond 8 checks. A function compiled with it (``@njit(pipeline_class=NoAliasCompiler)``)
    must be called with arrays that do not share memory.
    """

    def define_pipelines(self):
        self.state.flags.noalias = True
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]


#: Compiler options of the kernels that use these functions (``@njit(**KERNEL)``), and of
#: their loops over distinct arrays (``@njit(**LOOP)``: :class:`NoAliasCompiler`).
KERNEL = dict(cache=True, fastmath=FASTMATH, error_model="numpy")
LOOP = dict(KERNEL, pipeline_class=NoAliasCompiler)


@intrinsic
def _f64_from_i64(typingctx, bits):
    """The double whose IEEE 754 bit pattern is the int64 ``bits``."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def _i64_from_f64(typingctx, x):
    """The IEEE 754 bit pattern of the double ``x`` as an int64."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def sqrt(typingctx, x):
    """Square root as the LLVM intrinsic (one SIMD instruction; ``math.sqrt`` compiles to a
    C library call, kept for ``errno``, which stops a loop from vectorising). NaN for x < 0."""
    sig = types.float64(types.float64)

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.sqrt", [ir.DoubleType()])
        return builder.call(fn, [args[0]])

    return sig, codegen


def _split(value: Decimal, head_bits: int) -> tuple[float, float, float]:
    """``value`` as head + mid + tail doubles; head and mid have ``head_bits`` significant bits
    (so that ``k · head`` and ``k · mid`` are exact for |k| < 2^(53 - head_bits))."""
    head = _truncate(value, head_bits)
    mid = _truncate(value - head, head_bits)
    return float(head), float(mid), float(value - head - mid)


def _frexp(x: Decimal) -> tuple[Decimal, int]:
    """``x = m 2^e`` with 0.5 ≤ |m| < 1."""
    e = 0
    m = abs(x)
    while m >= 1:
        m /= 2
        e += 1
    while m < Decimal("0.5"):
        m *= 2
        e -= 1
    return (m if x > 0 else -m), e


def _truncate(x: Decimal, bits: int) -> Decimal:
    """``x`` cut to ``bits`` significant bits (exactly representable as a double)."""
    m, e = _frexp(x)
    q = int(m * (Decimal(2) ** bits))
    return Decimal(q) * (Decimal(2) ** (e - bits))


def _chebyshev(n: int, lo: Decimal, hi: Decimal) -> list[Decimal]:
    """Coefficients (ascending powers of z) of T_n((2z − lo − hi)/(hi − lo)), the Chebyshev
    polynomial of the first kind shifted to [lo, hi] (recurrence T_{k+1} = 2x T_k − T_{k−1})."""
    a = 2 / (hi - lo)
    b = -(lo + hi) / (hi - lo)
    t0, t1 = [Decimal(1)], [b, a]
    if n == 0:
        return t0
    for _ in range(n - 1):
        t2 = [Decimal(0)] * (len(t1) + 1)
        for i, c in enumerate(t1):
            t2[i] += 2 * b * c
            t2[i + 1] += 2 * a * c
        for i, c in enumerate(t0):
            t2[i] -= c
        t0, t1 = t1, t2
    return t1


def _economised(series: list[Decimal], lo: Decimal, hi: Decimal, budget: Decimal) -> tuple:
    """A shorter polynomial within ``budget`` of the (truncated Taylor) ``series`` on [lo, hi].

    Lanczos' economisation (Lanczos 1956, "Applied Analysis", ch. VII §8): the highest power
    c_n z^n is replaced by its expansion c_n (T_n − lower powers)/t_n, with t_n the leading
    coefficient of the shifted Chebyshev polynomial T_n, and the T_n term dropped; as |T_n| ≤ 1
    on [lo, hi], that costs at most |c_n / t_n|. Repeated while the summed cost stays within
    ``budget``. Exact decimal arithmetic (50 digits); returned highest power first, as doubles,
    for :func:`_horner`.
    """
    c = list(series)
    spent = Decimal(0)
    while len(c) > 1:
        n = len(c) - 1
        t = _chebyshev(n, lo, hi)
        f = c[n] / t[n]
        if spent + abs(f) > budget:
            break
        c = [ci - f * ti for ci, ti in zip(c, t, strict=False)][:n]
        spent += abs(f)
    return tuple(float(x) for x in reversed(c))


getcontext().prec = 60
_PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459")
_LN2 = Decimal(2).ln()
PIO2_1, PIO2_2, PIO2_3 = _split(_PI / 2, 32)  #: π/2 in three parts (Cody–Waite)
LN2_1, LN2_2, LN2_3 = _split(_LN2, 32)  #: ln 2 in three parts
PIO2 = float(_PI / 2)
PIO4 = float(_PI / 4)
PI = float(_PI)
TAN_PI_8 = float(Decimal(2).sqrt() - 1)  #: tan(π/8) = √2 − 1
SQRT2 = float(Decimal(2).sqrt())
INV_PIO2 = float(2 / _PI)
INV_LN2 = float(1 / _LN2)

#: Polynomial coefficients (highest power first), economised from the Taylor series to 2⁻⁵⁷
#: of the result on each reduced range (:func:`_economised`; the ranges are widened by 1e-6).
_WIDEN = Decimal("1.000001")
_H_ATAN = (Decimal(2).sqrt() - 1) ** 2 * _WIDEN  #: z = u² ≤ tan²(π/8)
_H_EXP = _LN2 / 2 * _WIDEN  #: |r| ≤ ln2/2
_H_TRIG = (_PI / 4) ** 2 * _WIDEN  #: z = r² ≤ (π/4)²
_H_LOG = (3 - 2 * Decimal(2).sqrt()) ** 2 * _WIDEN  #: z = s² ≤ ((√2 − 1)/(√2 + 1))²
_ULP = Decimal(2) ** -57
#: atan u = u + u z Q(z): Q_k = (−1)^(k+1)/(2k+3); atan(u)/u ≥ 0.93 for |u| ≤ tan(π/8).
ATAN_Q = _economised([Decimal((-1) ** (k + 1)) / (2 * k + 3) for k in range(30)], Decimal(0),
                     _H_ATAN, _ULP * Decimal("0.93") / _H_ATAN)  # fmt: skip
#: e^r = 1 + r + r² R(r): R_j = 1/(j+2)!; e^r ≥ 0.7 for |r| ≤ ln2/2.
EXP_R = _economised([1 / Decimal(math.factorial(j + 2)) for j in range(25)], -_H_EXP, _H_EXP,
                    _ULP * Decimal("0.7") / _H_EXP**2)  # fmt: skip
#: sin r = r + r z S(z): S_j = (−1)^(j+1)/(2j+3)!; sin(r)/r ≥ 0.9 for |r| ≤ π/4.
SIN_S = _economised([Decimal((-1) ** (j + 1)) / math.factorial(2 * j + 3) for j in range(15)],
                    Decimal(0), _H_TRIG, _ULP * Decimal("0.9") / _H_TRIG)  # fmt: skip
#: cos r = 1 − z C(z): C_j = (−1)^j/(2j+2)!; cos r ≥ 0.7 for |r| ≤ π/4.
COS_C = _economised([Decimal((-1) ** j) / math.factorial(2 * j + 2) for j in range(15)],
                    Decimal(0), _H_TRIG, _ULP * Decimal("0.7") / _H_TRIG)  # fmt: skip
#: ln m = 2s + 2s z L(z): L_j = 1/(2j+3) (atanh series), relative to 2s.
LOG_L = _economised([1 / Decimal(2 * j + 3) for j in range(20)], Decimal(0), _H_LOG,
                    _ULP / _H_LOG)  # fmt: skip
getcontext().prec = 28


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def _horner(c, z: float) -> float:
    """Σ c[i] z^(n−1−i) for a tuple ``c`` of n coefficients, highest power first (Horner)."""
    p = c[0]
    for i in range(1, len(c)):
        p = p * z + c[i]
    return p


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def atan(x: float) -> float:
    """Arc tangent [rad], |error| ≤ 4e-16 relative.

    Reduction: |x| > 1 → π/2 − atan(1/|x|); t > tan(π/8) → π/4 + atan((t − 1)/(t + 1)); then
    |u| ≤ tan(π/8) and atan u = u + u z Q(z), z = u², with Q the Taylor series economised to
    2⁻⁵⁷ of the result (:data:`ATAN_Q`, 11 terms instead of 21).
    """
    a = abs(x)
    big = a > 1.0
    t = 1.0 / a if big else a
    mid = t > TAN_PI_8
    u = (t - 1.0) / (t + 1.0) if mid else t
    z = u * u
    p = _horner(ATAN_Q, z)
    r = u + u * z * p
    if mid:
        r = r + PIO4
    if big:
        r = PIO2 - r
    return -r if x < 0.0 else r


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def atan2(y: float, x: float) -> float:
    """Four-quadrant arc tangent of ``y / x`` [rad] in (−π, π] (C99 ``atan2`` for finite
    arguments, not both zero: then 0)."""
    a = atan(y / x) if x != 0.0 else (PIO2 if y > 0.0 else (-PIO2 if y < 0.0 else 0.0))
    if x < 0.0:
        a = a + PI if y >= 0.0 else a - PI
    return a


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def sincos(x: float) -> tuple[float, float]:
    """``(sin x, cos x)``, |error| ≤ 4e-16 relative for |x| < 1e5 (absolute 2e-16·|x| above).

    Reduction: k = round(2x/π), r = x − k π/2 in three exact parts (|r| ≤ π/4); then
    sin r = r + r z S(z), cos r = 1 − z C(z) (z = r²) with S, C the Taylor series economised
    to 2⁻⁵⁷ (:data:`SIN_S`, :data:`COS_C`, 7 terms each instead of 9), and the quadrant k mod 4
    picks ± sin r or ± cos r.
    """
    k = float(int(x * INV_PIO2 + (0.5 if x >= 0.0 else -0.5)))
    r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3
    if not abs(x) < math.inf:  # ±inf (and NaN): NaN
        r = math.nan
    z = r * r
    s = r + r * z * _horner(SIN_S, z)
    c = 1.0 - z * _horner(COS_C, z)
    q = int(k) & 3  # k mod 4, also for negative k (two's complement)
    # quadrants 0..3: sin = s, c, -s, -c and cos = c, -s, -c, s (selects, not a switch, so
    # that loops over this function vectorise)
    odd = (q & 1) == 1
    sin_x = c if odd else s
    cos_x = s if odd else c
    if (q & 2) == 2:
        sin_x = -sin_x
    if ((q + 1) & 2) == 2:
        cos_x = -cos_x
    return sin_x, cos_x


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def sin(x: float) -> float:
    """Sine (:func:`sincos`)."""
    return sincos(x)[0]


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def cos(x: float) -> float:
    """Cosine (:func:`sincos`)."""
    return sincos(x)[1]


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def tan(x: float) -> float:
    """Tangent, sin x / cos x from one :func:`sincos`."""
    s, c = sincos(x)
    return s / c


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def _pow2(k: int) -> float:
    """2^k for an integer −1022 ≤ k ≤ 1023 (the exponent field of a double)."""
    return _f64_from_i64((k + 1023) << 52)


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def exp(x: float) -> float:
    """Exponential, |error| ≤ 4e-16 relative.

    Reduction: k = round(x/ln 2), r = x − k ln 2 in three exact parts (|r| ≤ ln2/2); then
    e^r = 1 + r + r² R(r) with R the Taylor series economised to 2⁻⁵⁷ (:data:`EXP_R`, 11
    terms instead of 13) and e^x = e^r 2^{k1} 2^{k2} with k = k1 + k2 (two factors, so that
    over- and underflow come out as in C).
    """
    if x > 800.0:
        x = 800.0
    elif x < -800.0:
        x = -800.0
    kf = float(int(x * INV_LN2 + (0.5 if x >= 0.0 else -0.5)))
    r = ((x - kf * LN2_1) - kf * LN2_2) - kf * LN2_3
    p = 1.0 + (r + (r * r) * _horner(EXP_R, r))
    k = int(kf)
    k1 = k >> 1
    return p * _pow2(k1) * _pow2(k - k1)


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def log(x: float) -> float:
    """Natural logarithm, |error| ≤ 4e-16 relative (away from x = 1: absolute 1e-16 there).

    Reduction: x = m 2^e from the bits (subnormals scaled by 2^54 first), m ∈ [√2/2, √2);
    ln m = 2 atanh s = 2s + 2s z L(z) with s = (m − 1)/(m + 1), |s| ≤ 0.1716, z = s², L the
    atanh series economised to 2⁻⁵⁷ (:data:`LOG_L`); ln x = e ln 2 + ln m.
    """
    tiny = x < 2.2250738585072014e-308
    xs = x * 18014398509481984.0 if tiny else x  # 2^54
    bits = _i64_from_f64(xs)
    e = ((bits >> 52) & 0x7FF) - 1023 - (54 if tiny else 0)
    m = _f64_from_i64((bits & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)
    if m > SQRT2:
        m = 0.5 * m
        e = e + 1
    s = (m - 1.0) / (m + 1.0)
    z = s * s
    p = _horner(LOG_L, z)
    lm = 2.0 * s + 2.0 * s * z * p
    ef = float(e)
    out = ef * LN2_1 + (ef * LN2_2 + (ef * LN2_3 + lm))
    if x == 0.0:
        return -math.inf
    if not x > 0.0:  # negative or NaN
        return math.nan
    if x == math.inf:
        return x
    return out


@njit(cache=True, forceinline=True, fastmath=FASTMATH, error_model="numpy")
def pow_pos(x: float, y: float) -> float:
    """``x ** y`` for x ≥ 0 (the Magic Formula's load and pressure exponents): e^{y ln x};
    ``0 ** y`` is 0 for y > 0, 1 for y = 0 and inf for y < 0; NaN for x < 0."""
    if x == 0.0:
        return 0.0 if y > 0.0 else (1.0 if y == 0.0 else math.inf)
    return exp(y * log(x))
