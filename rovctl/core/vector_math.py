r"""Float64 ``sin``, ``cos`` and ``log`` for the compiled backend, in arithmetic XLA vectorises.

XLA's CPU compiler evaluates a float64 ``sin``, ``cos`` or ``log`` of an array by calling
the C library once per element: a loop that holds one such call runs one element at a
time. In the compiled engine's loop of the thesis's NTSMC1 case, these calls took 45 % of
the processor's time (``perf`` samples in glibc's ``__ieee754_log_fma``, ``__sin_fma``
and ``__sincos_fma``). The functions here compute the same values with the polynomials of
fdlibm (Sun Microsystems' freely distributable libm, 1993; the C library of FreeBSD, Java's
``StrictMath`` and musl): the kernels ``__kernel_sin`` and ``__kernel_cos`` (k_sin.c,
k_cos.c) after a Cody-Waite reduction by :math:`\pi/2` in three parts (the medium case
of e_rem_pio2.c), and ``__ieee754_log`` (e_log.c). They are made of multiplications,
additions, comparisons and selections only, so the whole loop vectorises (four float64
lanes with AVX2).

Accuracy (tested against NumPy, which calls the C library, correctly rounded to within
one unit in the last place, ulp): ``sin`` and ``cos`` within 1 ulp for
:math:`|x| \le` :data:`REDUCTION_LIMIT`, ``log`` within 1 ulp for every positive normal
float64. (A subnormal argument is scaled by :math:`2^{54}` first; XLA's CPU code flushes
subnormal numbers to zero, so there ``log`` gives -inf, as ``jax.numpy.log`` does.)
Special values are those of the C library: ``sin(±0) = ±0``,
``sin(±inf) = cos(±inf) = NaN``, ``log(0) = -inf``, ``log(inf) = inf``, ``log(x < 0) =
NaN``, NaN in, NaN out. Beyond :data:`REDUCTION_LIMIT` the three-part reduction is no
longer exact by fdlibm's argument, so an array with an element there is computed by
``jax.numpy`` (the C library) instead: the choice is one ``lax.cond`` per call, on the whole
array. (XLA fuses ``x - n * PIO2_1`` into one multiply-add, which keeps the reduction
exact much further: measured on this project's machine, within 1e-16 of NumPy's sine up
to 1e12 rad, 3e-11 at 1e16, and wrong from about 1e17. The fall-back does not rely on it.)

Only arrays of at least :data:`MIN_SIZE` elements go this way. A number (``t`` of a
function of time alone, a parameter) keeps ``jax.numpy``'s function, which XLA computes
once per step, and so does a small array: there the polynomials and the test on the
arguments cost more than the C library's calls (measured on the thesis loop, 20 s at
1 ms, per run: 27 against 60 ms for one run, 8.2 against 10.2 ms for 20, 3.5 against
3.2 ms for 64, in two chunks of 32; 2.96 against 2.01 ms for 1000). The same run may
therefore differ in its last digits between batches of different sizes.
"""

from __future__ import annotations

from types import SimpleNamespace

__all__ = ["MIN_SIZE", "REDUCTION_LIMIT", "vector_functions"]

MIN_SIZE = 32
"""Fewest elements of an array computed with the polynomials (fewer: :mod:`jax.numpy`)."""

# k_sin.c: sin(r) = r + r^3 (S1 + r^2 S2 + ... + r^10 S6) on |r| <= pi/4
_S = (
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
)
# k_cos.c: cos(r) = 1 - r^2/2 + r^4 (C1 + r^2 C2 + ... + r^10 C6) on |r| <= pi/4
_C = (
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
)
# e_rem_pio2.c: pi/2 = PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T, the first three of at most 33
# bits (31, 32, 28: n * PIO2_i is exact for |n| < 2^20); PIO2_iT = pi/2 - (PIO2_1 + ... + PIO2_i)
_PIO2 = (
    (1.57079632673412561417e00, 6.07710050650619224932e-11),
    (6.07710050630396597660e-11, 2.02226624879595063154e-21),
    (2.02226624871116645580e-21, 8.47842766036889956997e-32),
)
_INVPIO2 = 6.36619772367581382433e-01  # 2 / pi
_TINY = 2.0**-27  # k_sin.c: sin(x) = x to the last bit below it
REDUCTION_LIMIT = 1647099.0
"""Largest :math:`|x|` (rad) reduced by :math:`\\pi/2` in three parts, e_rem_pio2.c's
medium case (its test ``ix < 0x413921fb``, about :math:`2^{20}\\pi/2`): the quotient stays
below :math:`2^{20}`, so its products with the 31- to 32-bit parts of :math:`\\pi/2` are
exact."""

# e_log.c: log(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2)), s = f / (2 + f), on
# sqrt(2)/2 <= 1 + f < sqrt(2); log(x) = k ln 2 + log(1 + f) with ln 2 = LN2_HI + LN2_LO
_LG = (
    6.666666666666735130e-01,
    3.999999999940941908e-01,
    2.857142874366239149e-01,
    2.222219843214978396e-01,
    1.818357216161805012e-01,
    1.531383769920937332e-01,
    1.479819860511658591e-01,
)
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_SQRT2 = 1.41421356237309514547  # float64 nearest sqrt(2)
_MIN_NORMAL = 2.0**-1022  # below: subnormal, scaled by 2^54 first (where not flushed to 0)
_TWO54 = 2.0**54
_TWO52 = 2.0**52
_TWO52_BITS = 0x4330000000000000  # the bits of 2^52: 2^52 + i for an integer i < 2^52
_MANT_MASK = 0x000FFFFFFFFFFFFF
_ONE_BITS = 0x3FF0000000000000  # the bits of 1.0


def _kernel_sin(x, y):
    # sin(x + y), |x| <= pi/4, |y| <= ulp(x) / 2 (k_sin.c with iy = 1)
    z = x * x
    v = z * x
    r = _S[1] + z * (_S[2] + z * (_S[3] + z * (_S[4] + z * _S[5])))
    return x - ((z * (0.5 * y - v * r) - y) - v * _S[0])


def _kernel_cos(x, y):
    # cos(x + y), |x| <= pi/4, |y| <= ulp(x) / 2 (k_cos.c)
    z = x * x
    r = z * (_C[0] + z * (_C[1] + z * (_C[2] + z * (_C[3] + z * (_C[4] + z * _C[5])))))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


def _reduce(x, n):
    # x - n pi/2 = y0 + y1 (e_rem_pio2.c's medium case, its three rounds always taken:
    # each adds 33 bits of pi/2, so the rounds its tests would skip change nothing)
    (p1, p1t), *rest = _PIO2
    r = x - n * p1
    w = n * p1t
    for p, pt in rest:
        t = r
        w = n * p
        r = t - w
        w = n * pt - ((t - r) - w)
    y0 = r - w
    return y0, (r - y0) - w


def vector_functions(jnp, lax) -> SimpleNamespace:
    """Return ``sin``, ``cos`` and ``log`` of float64 JAX arrays, vectorisable by XLA.

    Parameters
    ----------
    jnp, lax : module
        :mod:`jax.numpy` and :mod:`jax.lax` (passed in: JAX is an optional extra).

    Returns
    -------
    types.SimpleNamespace
        ``sin(x)``, ``cos(x)`` (x in rad) and ``log(x)``, elementwise, any shape; an
        argument of fewer than :data:`MIN_SIZE` elements is handed to :mod:`jax.numpy`'s
        own function.
    """

    def _reduced(x, shift):
        # x = n pi/2 + r, |r| <= pi/4 (about), and the quadrant (n + shift) mod 4
        n = jnp.round(x * _INVPIO2)
        y0, y1 = _reduce(x, n)
        k = n + shift
        k = k - 4.0 * jnp.floor(0.25 * k)  # 0, 1, 2 or 3, in float64 (AVX2 has no
        # vector conversion from float64 to int64)
        v = jnp.where((k == 0.0) | (k == 2.0), _kernel_sin(y0, y1), _kernel_cos(y0, y1))
        v = jnp.where(k >= 2.0, -v, v)
        if shift:
            return v
        return jnp.where(jnp.abs(x) < _TINY, x, v)  # sin(x) = x there, -0 and subnormals too

    def _trig(x, shift, library):
        x = jnp.asarray(x)
        if x.size < MIN_SIZE:
            return library(x)
        far = jnp.any(jnp.abs(x) > REDUCTION_LIMIT)
        return lax.cond(far, library, lambda v: _reduced(v, shift), x)

    def sin(x):
        return _trig(x, 0.0, jnp.sin)

    def cos(x):
        return _trig(x, 1.0, jnp.cos)

    def log(x):
        x = jnp.asarray(x)
        if x.size < MIN_SIZE:
            return jnp.log(x)
        # x = 2^k (1 + f), sqrt(2)/2 <= 1 + f < sqrt(2), read from the bits (integer shifts
        # and masks vectorise; AVX2 has no vector conversion from int64 to float64, so the
        # exponent field becomes a float64 by the 2^52 trick)
        tiny = x < _MIN_NORMAL
        bits = lax.bitcast_convert_type(jnp.where(tiny, x * _TWO54, x), jnp.int64)
        field = lax.bitcast_convert_type(((bits >> 52) & 0x7FF) | _TWO52_BITS, x.dtype)
        mant = lax.bitcast_convert_type((bits & _MANT_MASK) | _ONE_BITS, x.dtype)  # [1, 2)
        high = mant > _SQRT2
        f = jnp.where(high, 0.5 * mant, mant) - 1.0
        k = (field - _TWO52) - jnp.where(tiny, 1077.0, 1023.0) + jnp.where(high, 1.0, 0.0)
        s = f / (2.0 + f)
        z = s * s
        w = z * z
        r = z * (_LG[0] + w * (_LG[2] + w * (_LG[4] + w * _LG[6]))) + w * (
            _LG[1] + w * (_LG[3] + w * _LG[5])
        )
        hfsq = 0.5 * f * f
        y = k * _LN2_HI - ((hfsq - (s * (hfsq + r) + k * _LN2_LO)) - f)
        y = jnp.where(x == 0.0, -jnp.inf, y)
        y = jnp.where(x == jnp.inf, jnp.inf, y)
        return jnp.where((x < 0.0) | (x != x), jnp.nan, y)

    return SimpleNamespace(sin=sin, cos=cos, log=log)
