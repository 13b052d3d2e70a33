#!/usr/bin/env python3
"""Constants and reference values of `crates/core/src/fastmath.rs`, from mpmath (256-bit).

    python3 fastmath_ref.py tables    # the Rust constants of fastmath.rs (exp table, ln2/128 split,
                                      # tanh polynomial, tanh saturation threshold)
    python3 fastmath_ref.py worst     # the doubles closest to a multiple of pi/2, |x| < 2^21
    python3 fastmath_ref.py ref > fastmath_ref.txt   # the reference points of tests/fastmath.rs
    python3 fastmath_ref.py sweep 200000 777 > /tmp/sweep.txt   # 1.7 million random points (1 min)

A sweep file is checked by an ignored test (release build, a few seconds):

    FASTMATH_SWEEP=/tmp/sweep.txt cargo test --release -p impedance-core --test fastmath \
      sweep -- --ignored --nocapture

Needs `mpmath` (pip install mpmath; 1.3 used). Everything is seeded, so the output is reproducible.

Reference format, one point a line, all numbers as the hex of their f64 bits:

    sc X SIN SIN_FRAC COS COS_FRAC
    th X HI FRAC
    ex X HI FRAC

where HI is the correctly rounded value and FRAC = (exact - HI) / ulp, in [-1/2, 1/2], with ulp
the spacing of doubles in the exact value's binade (2^-1074 for subnormals). A test measures the
error of y in ulps as `|(y - HI) / ulp - FRAC|`, exact to about 2^-50 ulp at every magnitude.
"""
import math
import random
import struct
import sys

import mpmath

mpmath.mp.prec = 256


def bits(f):
    return struct.unpack('<Q', struct.pack('<d', f))[0]


def to_double(v):
    """Round-to-nearest conversion, checked against both neighbours (subnormals by hand: mpmath
    rounds them twice)."""
    if v != 0 and abs(v) < mpmath.mpf(2) ** -1022:
        u = v * mpmath.mpf(2) ** 1074
        m = int(mpmath.floor(u))
        d = u - m
        if d > 0.5 or (d == 0.5 and m % 2 == 1):
            m += 1
        return m * 2.0 ** -1074
    f = float(v)
    if f != 0 and math.isfinite(f):
        up, down = math.nextafter(f, math.inf), math.nextafter(f, -math.inf)
        assert abs(mpmath.mpf(f) - v) <= abs(mpmath.mpf(up) - v)
        assert abs(mpmath.mpf(f) - v) <= abs(mpmath.mpf(down) - v)
    return f


def ulp_of_exact(v, hi):
    """The spacing of doubles in the binade of the exact value v (hi = v rounded)."""
    if hi == 0 or abs(v) < mpmath.mpf(2) ** -1022:
        return mpmath.mpf(2) ** -1074
    e = math.frexp(abs(hi))[1] - 1  # 2^e <= |hi| < 2^(e+1)
    if abs(mpmath.mpf(hi)) == mpmath.mpf(2) ** e and abs(v) < abs(mpmath.mpf(hi)):
        e -= 1  # v lies just below a power of two
    return mpmath.mpf(2) ** (max(e, -1022) - 52)


def hilo(v):
    """(HI, FRAC): the correct rounding of v and (v - HI) / ulp."""
    hi = to_double(v)
    if not math.isfinite(hi):
        return hi, 0.0  # overflow: the correct rounding is inf
    frac = float((v - mpmath.mpf(hi)) / ulp_of_exact(v, hi))
    assert abs(frac) <= 0.5
    return hi, frac


def tables():
    n = 128
    print('// 2^(i/128) = H (1 + T): (T bits, H bits), i = 0..127.')
    print('const EXP_TABLE: [(u64, u64); 128] = [')
    for i in range(n):
        v = mpmath.mpf(2) ** (mpmath.mpf(i) / n)
        h = to_double(v)
        t = to_double((v - mpmath.mpf(h)) / mpmath.mpf(h))
        print('    (0x%016x, 0x%016x),' % (bits(t), bits(h)))
    print('];')
    ln2n = mpmath.log(2) / n
    e = math.floor(math.log2(float(ln2n)))
    q = int(mpmath.floor(ln2n * mpmath.mpf(2) ** (31 - e)))  # 32 significant bits
    hi = q * 2.0 ** (e - 31)
    lo = to_double(ln2n - mpmath.mpf(hi))
    print('INV_LN2_N = 0x%016x  (128/ln2)' % bits(to_double(n / mpmath.log(2))))
    print('LN2_HI_N  = 0x%016x  (ln2/128, 32 bits)' % bits(hi))
    print('LN2_LO_N  = 0x%016x' % bits(lo))

    # tanh(x) = x + x z P(z), z = x^2, |x| < 1/8: near-minimax (Chebyshev) fit of
    # P(z) = (tanh(sqrt z)/sqrt z - 1)/z on [0, 1/64], degree 5.
    def g(z):
        if z == 0:
            return mpmath.mpf(-1) / 3
        s = mpmath.sqrt(z)
        return (mpmath.tanh(s) / s - 1) / z
    c, err = mpmath.chebyfit(g, [0, mpmath.mpf(1) / 64], 6, error=True)
    for i, v in enumerate(reversed(c)):
        print('TANH_P%d = 0x%016x  // %s' % (i, bits(to_double(v)), mpmath.nstr(v, 17)))
    print('// fit error %s' % mpmath.nstr(err, 3))
    # Smallest double x with tanh(x) > 1 - 2^-54, i.e. rounding to 1.
    xs = mpmath.atanh(1 - mpmath.mpf(2) ** -54)
    f = to_double(xs)
    if mpmath.mpf(f) < xs:
        f = math.nextafter(f, math.inf)
    print('TANH_SAT = 0x%016x  // %r' % (bits(f), f))


def worst(count=40, limit=2.0 ** 21):
    """For every k with k pi/2 < limit, the double nearest to k pi/2; the `count` closest."""
    F = 320
    P = int(mpmath.floor(mpmath.pi / 2 * mpmath.mpf(2) ** F))
    best = []
    for k in range(1, int(limit / (math.pi / 2)) + 1):
        v = k * P
        e = v.bit_length() - 1 - F
        sh = F + e - 52
        m = (v + (1 << (sh - 1))) >> sh
        d = abs(v - (m << sh))
        best.append((d, k, m * 2.0 ** (e - 52)))
        if len(best) > 4 * count:
            best.sort()
            del best[count:]
    best.sort()
    return [(k, x, math.log2(d) - F) for d, k, x in best[:count]]


# Points where the implementation's error came out largest in an offline sweep of 1.7 million
# random points (see fastmath.rs); kept so that the tests see the worst cases found.
HARD = {
    'sc': [7.392051646555515e-1, 5.421520527806784e0, -2.35388446559186e0, -1.2348803969702307e4,
           -7.642788083606522e-1, -7.0635321141606155e0, -3.322697707127913e5, 5.840919282715097e5,
           2.328270273362909e0, 3.8692454164017747e0],
    'th': [1.2349220821107887e-1, 2.1533390728541468e-1, 1.366218936714234e-1, 3.056008142836155e0,
           2.3036092137139708e-1, 1.2359483759469901e-1],
    'ex': [-6.142690234616799e-2, 2.5213463753270184e2, 4.614975589432888e2, 5.225352433263364e-1,
           -2.1107459395169542e1, -3.430861762129207e-9],
}


def ref(out):
    rnd = random.Random(20261214)

    def emit_sc(x):
        x = float(x)
        s, c = hilo(mpmath.sin(x)), hilo(mpmath.cos(x))
        out.write('sc %016x %016x %016x %016x %016x\n' % (bits(x), bits(s[0]), bits(s[1]), bits(c[0]), bits(c[1])))

    def emit(tag, f, x):
        x = float(x)
        h = hilo(f(x))
        out.write('%s %016x %016x %016x\n' % (tag, bits(x), bits(h[0]), bits(h[1])))

    def around(x, n):
        ys = [x]
        up = down = x
        for _ in range(n):
            up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
            ys += [up, down]
        return ys

    # sincos
    xs = []
    xs += [rnd.choice([-1, 1]) * 2.0 ** rnd.uniform(-30, 20) for _ in range(150)]
    xs += [rnd.uniform(-10, 10) for _ in range(100)]
    xs += [rnd.uniform(-6e5, 6e5) for _ in range(50)]
    for k, x, _ in worst(24):
        xs += around(x, 1)
        xs += [-x]
    for k in [1, 2, 3, 4, 5, 6, 7, 8, 100, 1000, 10 ** 4, 10 ** 5, 600000, 667000]:
        xs += [to_double(k * mpmath.pi / 2)]
    xs += around(math.pi / 4, 2) + around(9 * math.pi / 4, 2) + around(2.0 ** 20, 2)
    xs += HARD['sc']
    for x in xs:
        emit_sc(x)
    # tanh
    ts = []
    ts += [rnd.choice([-1, 1]) * 2.0 ** rnd.uniform(-30, math.log2(19.1)) for _ in range(120)]
    ts += [rnd.uniform(0.125, 3.0) for _ in range(120)]
    ts += [rnd.uniform(3.0, 19.07) for _ in range(60)]
    ts += [rnd.uniform(0.0, 0.125) for _ in range(40)]
    ts += [rnd.choice([-1, 1]) * rnd.uniform(19.07, 400.0) for _ in range(10)]
    for b in [0.125, 3.0, 19.061547465398498]:
        ts += around(b, 2)
    ts += HARD['th']
    for x in ts:
        emit('th', mpmath.tanh, x)
    # exp
    es = []
    es += [rnd.uniform(-708, 708) for _ in range(150)]
    es += [rnd.uniform(-1, 1) for _ in range(100)]
    es += [rnd.uniform(-60, 0) for _ in range(60)]
    es += [rnd.choice([-1, 1]) * 2.0 ** rnd.uniform(-60, -1) for _ in range(40)]
    es += [rnd.uniform(-745, -700) for _ in range(20)] + [rnd.uniform(700, 709.7) for _ in range(20)]
    for b in [700.0, -700.0, 708.0, -708.0, 709.782712893384, -745.1332191019411, -745.1332191019412]:
        es += around(b, 2)
    es += HARD['ex']
    for x in es:
        emit('ex', mpmath.exp, x)


def sweep(out, n, seed):
    """Random points for the offline sweeps behind the bounds of fastmath.rs (seeds 777, 4242)."""
    rnd = random.Random(seed)

    def emit(tag, x, *vals):
        parts = [tag, '%016x' % bits(x)]
        for v in vals:
            h = hilo(v)
            parts += ['%016x' % bits(h[0]), '%016x' % bits(h[1])]
        out.write(' '.join(parts) + '\n')

    xs = [rnd.choice([-1, 1]) * 2.0 ** rnd.uniform(-30, 21) for _ in range(n)]
    xs += [rnd.uniform(-10, 10) for _ in range(n)]
    xs += [rnd.uniform(-6e5, 6e5) for _ in range(n // 4)]
    for _, x, _ in worst(20):
        for j in range(-3, 4):
            y = x
            for _ in range(abs(j)):
                y = math.nextafter(y, math.inf if j > 0 else -math.inf)
            xs += [y, -y]
    for k in list(range(1, 200)) + [rnd.randrange(1, 667000) for _ in range(2000)]:
        xs.append(to_double(k * mpmath.pi / 2))
    for x in xs:
        emit('sc', x, mpmath.sin(x), mpmath.cos(x))
    ts = [rnd.choice([-1, 1]) * 2.0 ** rnd.uniform(-30, math.log2(19.07)) for _ in range(n)]
    ts += [rnd.uniform(0, 1.0) for _ in range(n)]
    ts += [rnd.uniform(0.1, 0.13) for _ in range(n // 4)]
    ts += [rnd.uniform(18.5, 20.5) for _ in range(n // 4)]
    ts += [rnd.uniform(0.125, 3.0) for _ in range(n // 2)]
    ts += [rnd.uniform(3.0, 19.07) for _ in range(n // 2)]
    for x in ts:
        emit('th', x, mpmath.tanh(x))
    es = [rnd.uniform(-708, 708) for _ in range(n)]
    es += [rnd.uniform(-1, 1) for _ in range(n)]
    es += [rnd.choice([-1, 1]) * 2.0 ** rnd.uniform(-60, -1) for _ in range(n // 4)]
    es += [rnd.uniform(-60, 0) for _ in range(n // 4)]
    es += [rnd.uniform(-746, -708) for _ in range(n // 8)]
    es += [rnd.uniform(708, 709.8) for _ in range(n // 8)]
    for x in es:
        emit('ex', x, mpmath.exp(x))


if __name__ == '__main__':
    cmd = sys.argv[1] if len(sys.argv) > 1 else 'ref'
    if cmd == 'tables':
        tables()
    elif cmd == 'worst':
        for k, x, lr in worst():
            print('k = %8d  x = %-24r (%s)  log2|x - k pi/2| = %.2f' % (k, x, x.hex(), lr))
    elif cmd == 'sweep':
        sweep(sys.stdout, int(sys.argv[2]), int(sys.argv[3]))
    else:
        ref(sys.stdout)
