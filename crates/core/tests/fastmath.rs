//! `fastmath`: the error bounds of its docs against 256-bit reference values, the distance to
//! `libm` on dense grids and random points, special values, identities, and the exact output bits
//! (pinned values and a hash over a grid), so that a changed polynomial, a reordered evaluation
//! or a fused multiply-add shows on every target.
//!
//! The reference points (`tests/data/fastmath_ref.txt`, from `tests/data/fastmath_ref.py ref`:
//! each argument with the correctly rounded result and the exact one's distance to it in ulps)
//! are compiled in, so the same assertions run natively, in Node and in Chromium.

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use common::Rng;
use impedance_core::fastmath::{exp, sincos, tanh, EXP_FAST_MAX, SINCOS_FAST_MAX, TANH_SATURATION};
use wasm_bindgen_test::wasm_bindgen_test;

/// Grid points per unit of work (the same on every target: a debug wasm32 build runs the file in
/// about 1.3 s in Chromium).
const DENSITY: usize = 10;

// The bounds the module's docs state, in ulps of the exact value (fast paths).
const SINCOS_MAX_ERR: f64 = 0.77;
const TANH_MAX_ERR: f64 = 0.52;
const EXP_MAX_ERR: f64 = 0.54;

/// `[lo, hi]` where `libm::tanh` is off by more than 1 ulp (musl's expm1(-2x) branch), so that
/// `fastmath::tanh` may be 2 ulp from it.
const TANH_LIBM_2ULP: (f64, f64) = (0.03125, 0.25542);

const REFERENCE: &str = include_str!("data/fastmath_ref.txt");

// ---------------------------------------------------------------------------------------------
// helpers

/// A monotonic integer image of an f64 (`-0` and `+0` both map to 0).
fn ordered(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    if b < 0 {
        -(b & i64::MAX)
    } else {
        b
    }
}

/// Distance in representable doubles; both NaN is 0, one NaN is `u64::MAX`.
fn ulps(a: f64, b: f64) -> u64 {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => 0,
        (false, false) => ordered(a).abs_diff(ordered(b)),
        _ => u64::MAX,
    }
}

/// The ulp of the exact value (correctly rounded to `hi`, `frac` ulps away from it): the spacing
/// of doubles in its binade, 2^-1074 for subnormals (the rule of `fastmath_ref.py`).
fn ulp_of(hi: f64, frac: f64) -> f64 {
    let e = (hi.to_bits() >> 52) & 0x7ff; // biased exponent; the ulp is 2^(e - 1075)
    let u = match e {
        0 => f64::from_bits(1),
        1..=52 => f64::from_bits(1 << (e - 1)),
        _ => f64::from_bits((e - 52) << 52),
    };
    // A power of two with the exact value just below it: the binade below, half the spacing.
    let power_of_two = hi.to_bits() & ((1 << 52) - 1) == 0;
    if e > 1 && power_of_two && frac != 0.0 && (frac < 0.0) != (hi < 0.0) {
        u * 0.5
    } else {
        u
    }
}

/// Error of `y` in ulps of the exact value `hi + frac ulp` (`(y - hi) / ulp` is exact).
fn err_ulps(y: f64, hi: f64, frac: f64) -> f64 {
    ((y - hi) / ulp_of(hi, frac) - frac).abs()
}

fn hex(s: &str) -> f64 {
    f64::from_bits(u64::from_str_radix(s, 16).expect("hex f64 bits"))
}

/// Largest error seen, and where.
#[derive(Default)]
struct Max {
    err: f64,
    at: f64,
    n: usize,
}

impl Max {
    fn add(&mut self, err: f64, x: f64) {
        self.n += 1;
        if err > self.err || err.is_nan() {
            self.err = err;
            self.at = x;
        }
    }
}

/// Largest `|fast - libm|` in ulps over `xs`, the number of bit-equal outputs, and the worst x.
fn max_ulps(
    xs: impl Iterator<Item = f64>,
    f: impl Fn(f64) -> (f64, f64),
) -> (u64, usize, usize, f64) {
    let (mut worst, mut equal, mut n, mut at) = (0, 0, 0, f64::NAN);
    for x in xs {
        let (a, b) = f(x);
        let d = ulps(a, b);
        if d > worst {
            worst = d;
            at = x;
        }
        if a.to_bits() == b.to_bits() {
            equal += 1;
        }
        n += 1;
    }
    (worst, equal, n, at)
}

fn linspace(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| lo + (hi - lo) * (i as f64 / (n - 1) as f64))
}

/// `n` points log-spaced in `[lo, hi]` (`lo > 0`), each with both signs.
fn logspace(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    let (a, b) = (libm::log(lo), libm::log(hi));
    (0..n).flat_map(move |i| {
        let x = libm::exp(a + (b - a) * (i as f64 / (n - 1) as f64));
        [x, -x]
    })
}

/// The `k` doubles on each side of `x`, and `x`, in increasing order.
fn around(x: f64, k: u64) -> impl Iterator<Item = f64> {
    let o = ordered(x);
    let k = k as i64;
    (o - k..=o + k).map(|o| {
        if o < 0 {
            -f64::from_bits(o.unsigned_abs())
        } else {
            f64::from_bits(o as u64)
        }
    })
}

fn sin_pair(x: f64) -> (f64, f64) {
    (sincos(x).0, libm::sincos(x).0)
}

fn cos_pair(x: f64) -> (f64, f64) {
    (sincos(x).1, libm::sincos(x).1)
}

/// 64-bit FNV-1a over the bits of a sequence of f64.
fn fnv(values: impl Iterator<Item = f64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for byte in v.to_bits().to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

// ---------------------------------------------------------------------------------------------
// accuracy against the reference values

/// The largest errors over a reference text (format of `tests/data/fastmath_ref.py`): of the
/// fast paths, and of libm on the same points. Points outside a fast path must give libm's bits.
#[derive(Default)]
struct Report {
    sin: Max,
    cos: Max,
    tanh: Max,
    exp: Max,
    libm_sin: Max,
    libm_cos: Max,
    libm_tanh: Max,
    libm_exp: Max,
    fallback: usize,
}

fn measure(text: &str) -> Report {
    let mut r = Report::default();
    for line in text.lines() {
        let f: Vec<&str> = line.split(' ').collect();
        let x = hex(f[1]);
        match f[0] {
            "sc" => {
                let (s, c) = sincos(x);
                let (ls, lc) = libm::sincos(x);
                if x.abs() < SINCOS_FAST_MAX {
                    let (sh, sf, ch, cf) = (hex(f[2]), hex(f[3]), hex(f[4]), hex(f[5]));
                    r.sin.add(err_ulps(s, sh, sf), x);
                    r.cos.add(err_ulps(c, ch, cf), x);
                    r.libm_sin.add(err_ulps(ls, sh, sf), x);
                    r.libm_cos.add(err_ulps(lc, ch, cf), x);
                } else {
                    assert_eq!(
                        (s.to_bits(), c.to_bits()),
                        (ls.to_bits(), lc.to_bits()),
                        "sincos({x:e}) is libm's beyond the fast range"
                    );
                    r.fallback += 1;
                }
            }
            "th" => {
                let (h, fr) = (hex(f[2]), hex(f[3]));
                r.tanh.add(err_ulps(tanh(x), h, fr), x);
                r.libm_tanh.add(err_ulps(libm::tanh(x), h, fr), x);
            }
            "ex" => {
                if x.abs() <= EXP_FAST_MAX {
                    let (h, fr) = (hex(f[2]), hex(f[3]));
                    r.exp.add(err_ulps(exp(x), h, fr), x);
                    r.libm_exp.add(err_ulps(libm::exp(x), h, fr), x);
                } else {
                    assert_eq!(
                        exp(x).to_bits(),
                        libm::exp(x).to_bits(),
                        "exp({x:e}) is libm's beyond the fast range"
                    );
                    r.fallback += 1;
                }
            }
            other => panic!("unknown reference line kind {other:?}"),
        }
    }
    r
}

impl Report {
    /// Assert the documented bounds; print the maxima.
    fn check(&self) {
        for (name, m, l, bound) in [
            ("sin", &self.sin, &self.libm_sin, SINCOS_MAX_ERR),
            ("cos", &self.cos, &self.libm_cos, SINCOS_MAX_ERR),
            ("tanh", &self.tanh, &self.libm_tanh, TANH_MAX_ERR),
            ("exp", &self.exp, &self.libm_exp, EXP_MAX_ERR),
        ] {
            println!(
                "{name}: {} points, max error {:.4} ulp at {:e} (libm: {:.4} ulp at {:e})",
                m.n, m.err, m.at, l.err, l.at
            );
            assert!(
                m.err <= bound,
                "{name}: {:.4} ulp at x = {:e} ({} points), bound {bound}",
                m.err,
                m.at,
                m.n
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn accuracy_against_256_bit_reference() {
    let r = measure(REFERENCE);
    // The whole file was read (a truncated file would pass the bounds vacuously).
    assert!(
        r.sin.n > 400 && r.tanh.n > 350 && r.exp.n > 350 && r.fallback > 60,
        "reference points: {} {} {} {}",
        r.sin.n,
        r.tanh.n,
        r.exp.n,
        r.fallback
    );
    r.check();
    // The file holds the worst points found by the offline sweeps, so the maxima nearly reach
    // the bounds: a less accurate implementation, or a lost point, shows.
    for (name, m, bound) in [
        ("sin", &r.sin, SINCOS_MAX_ERR),
        ("cos", &r.cos, SINCOS_MAX_ERR),
        ("tanh", &r.tanh, TANH_MAX_ERR),
        ("exp", &r.exp, EXP_MAX_ERR),
    ] {
        assert!(
            m.err > bound - 0.03,
            "{name}: max error {:.4} ulp is far below its bound {bound}: update the docs and bounds",
            m.err
        );
    }
    // The docs' statements about libm itself.
    assert!(
        r.libm_tanh.err > 2.0,
        "libm::tanh max error {:.4} ulp (docs: 2.17)",
        r.libm_tanh.err
    );
    assert!(
        r.libm_exp.err > 0.8,
        "libm::exp max error {:.4} ulp (docs: 0.856)",
        r.libm_exp.err
    );
}

/// The offline sweep behind the documented bounds (native only, not run by default):
///
/// ```text
/// python3 crates/core/tests/data/fastmath_ref.py sweep 200000 777 > /tmp/sweep.txt
/// FASTMATH_SWEEP=/tmp/sweep.txt cargo test --release -p impedance-core --test fastmath \
///   sweep -- --ignored --nocapture
/// ```
#[cfg(not(target_arch = "wasm32"))]
#[test]
#[ignore = "needs FASTMATH_SWEEP, a file of fastmath_ref.py sweep"]
fn sweep() {
    let path =
        std::env::var("FASTMATH_SWEEP").expect("FASTMATH_SWEEP=<fastmath_ref.py sweep output>");
    let text = std::fs::read_to_string(&path).expect("readable sweep file");
    measure(&text).check();
}

// ---------------------------------------------------------------------------------------------
// distance to libm

#[wasm_bindgen_test(unsupported = test)]
fn sincos_within_one_ulp_of_libm() {
    let n = 100_000 * DENSITY;
    // The ladder's thresholds (3, 5, 7, 9 pi/4), the near-multiples it leaves to the general
    // reduction, pi/4 and the fallback boundary.
    let edges = [
        FRAC_PI_4,
        3.0 * FRAC_PI_4,
        5.0 * FRAC_PI_4,
        7.0 * FRAC_PI_4,
        9.0 * FRAC_PI_4,
        FRAC_PI_2,
        PI,
        1.5 * PI,
        2.0 * PI,
        SINCOS_FAST_MAX,
    ];
    let grids: Vec<(&str, Vec<f64>)> = vec![
        ("[-10, 10]", linspace(-10.0, 10.0, 2 * n).collect()),
        (
            "[-2^20, 2^20]",
            linspace(-SINCOS_FAST_MAX, SINCOS_FAST_MAX, n).collect(),
        ),
        ("w t <= 6e5", linspace(0.0, 6e5, n).collect()),
        ("log 1e-300..1e7", logspace(1e-300, 1e7, n / 2).collect()),
        (
            "edges",
            edges
                .iter()
                .flat_map(|&e| {
                    around(e, 500 * DENSITY as u64).chain(around(-e, 500 * DENSITY as u64))
                })
                .collect(),
        ),
    ];
    for (name, xs) in &grids {
        for (which, f) in [
            ("sin", sin_pair as fn(f64) -> (f64, f64)),
            ("cos", cos_pair),
        ] {
            let (worst, equal, count, at) = max_ulps(xs.iter().copied(), f);
            assert!(
                worst <= 1,
                "{which} on {name}: {worst} ulp from libm at x = {at:e}"
            );
            assert!(
                equal as f64 >= 0.98 * count as f64,
                "{which} on {name}: only {equal} of {count} equal to libm"
            );
        }
    }
    // Beyond the fast range: libm's bits.
    for x in logspace(SINCOS_FAST_MAX, 1e300, n / 10) {
        let (s, c) = sincos(x);
        let (ls, lc) = libm::sincos(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (ls.to_bits(), lc.to_bits()),
            "sincos({x:e}) beyond 2^20"
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn tanh_within_one_ulp_of_libm_and_two_where_libm_is_off() {
    let n = 200_000 * DENSITY;
    let grids: Vec<(&str, Vec<f64>)> = vec![
        ("[-25, 25]", linspace(-25.0, 25.0, n).collect()),
        ("[0, 0.6]", linspace(0.0, 0.6, n).collect()),
        ("log 1e-320..1e5", logspace(1e-320, 1e5, n / 4).collect()),
        (
            "edges",
            [0.125, 3.0, TANH_SATURATION]
                .iter()
                .flat_map(|&e| around(e, 500 * DENSITY as u64))
                .collect(),
        ),
    ];
    for (name, xs) in &grids {
        let band = |x: f64| x.abs() >= TANH_LIBM_2ULP.0 && x.abs() <= TANH_LIBM_2ULP.1;
        let (w_out, _, _, at_out) = max_ulps(xs.iter().copied().filter(|&x| !band(x)), |x| {
            (tanh(x), libm::tanh(x))
        });
        let (w_in, _, _, at_in) = max_ulps(xs.iter().copied().filter(|&x| band(x)), |x| {
            (tanh(x), libm::tanh(x))
        });
        assert!(
            w_out <= 1,
            "tanh on {name}: {w_out} ulp from libm at x = {at_out:e}"
        );
        assert!(
            w_in <= 2,
            "tanh on {name}: {w_in} ulp from libm at x = {at_in:e} (libm's 2-ulp band)"
        );
    }
    // From 3 up the plain formula gives libm's bits nearly everywhere.
    let (worst, equal, count, at) =
        max_ulps(linspace(3.0, 25.0, n / 4), |x| (tanh(x), libm::tanh(x)));
    assert!(
        worst <= 1 && equal as f64 >= 0.999 * count as f64,
        "tanh on [3, 25]: {worst} ulp from libm at {at:e}, {equal} of {count} equal"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn exp_within_one_ulp_of_libm() {
    let n = 200_000 * DENSITY;
    let grids: Vec<(&str, Vec<f64>)> = vec![
        ("[-750, 710]", linspace(-750.0, 710.0, n).collect()),
        ("[-1, 1]", linspace(-1.0, 1.0, n / 2).collect()),
        ("-beta t in [-6e4, 0]", linspace(-6e4, 0.0, n / 4).collect()),
        ("log 1e-320..1e3", logspace(1e-320, 1e3, n / 4).collect()),
        (
            "edges",
            [
                0.0625,
                EXP_FAST_MAX,
                709.782712893384,
                745.1332191019411,
                746.0,
            ]
            .iter()
            .flat_map(|&e| around(e, 500 * DENSITY as u64).chain(around(-e, 500 * DENSITY as u64)))
            .collect(),
        ),
    ];
    for (name, xs) in &grids {
        let (worst, equal, count, at) = max_ulps(xs.iter().copied(), |x| (exp(x), libm::exp(x)));
        assert!(
            worst <= 1,
            "exp on {name}: {worst} ulp from libm at x = {at:e}"
        );
        assert!(
            equal as f64 >= 0.85 * count as f64,
            "exp on {name}: only {equal} of {count} equal to libm"
        );
    }
    // Outside the fast range: libm's bits (subnormal results, overflow, the zero below -746).
    let outside = linspace(-2e3, -EXP_FAST_MAX - 1e-9, n / 4).chain(linspace(
        EXP_FAST_MAX + 1e-9,
        2e3,
        n / 4,
    ));
    let (worst, equal, count, at) = max_ulps(outside, |x| (exp(x), libm::exp(x)));
    assert!(
        worst == 0 && equal == count,
        "exp outside [-700, 700] differs from libm at {at:e}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn random_bit_patterns_and_random_loop_arguments() {
    let mut rng = Rng::new(0x5EED_FA57_0000_0001);
    let n = 20_000 * DENSITY;
    let band = |x: f64| x.abs() >= TANH_LIBM_2ULP.0 && x.abs() <= TANH_LIBM_2ULP.1;
    for i in 0..n {
        // Every kind of double: any sign, exponent and mantissa (NaN, inf, subnormal included).
        let raw = f64::from_bits(rng.next_u64());
        // The loop's own arguments: angles, w t, v / v_s, -beta t.
        let q = rng.range(-20.0, 20.0);
        let wt = rng.range(0.0, 1000.0) * rng.range(0.0, 600.0);
        let v = rng.range(-1e4, 1e4) / libm::exp(rng.range(-14.0, 2.0));
        let bt = -rng.range(0.0, 100.0) * rng.range(0.0, 600.0);
        for x in [raw, q, wt] {
            let (s, c) = sincos(x);
            let (ls, lc) = libm::sincos(x);
            assert!(
                ulps(s, ls) <= 1 && ulps(c, lc) <= 1,
                "#{i}: sincos({x:e}) = ({s:e}, {c:e}), libm ({ls:e}, {lc:e})"
            );
        }
        for x in [raw, v, v * 1e-3] {
            let limit = if band(x) { 2 } else { 1 };
            assert!(
                ulps(tanh(x), libm::tanh(x)) <= limit,
                "#{i}: tanh({x:e}) = {:e}, libm {:e}",
                tanh(x),
                libm::tanh(x)
            );
        }
        for x in [raw, bt, bt * 1e-4] {
            assert!(
                ulps(exp(x), libm::exp(x)) <= 1,
                "#{i}: exp({x:e}) = {:e}, libm {:e}",
                exp(x),
                libm::exp(x)
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// special values and identities

#[wasm_bindgen_test(unsupported = test)]
fn special_values() {
    let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
    let sub = f64::from_bits(1); // 4.9e-324
                                 // sincos: signed zeros, tiny and subnormal arguments.
    assert_eq!(bits(sincos(0.0)), bits((0.0, 1.0)));
    assert_eq!(bits(sincos(-0.0)), bits((-0.0, 1.0)));
    for x in [
        sub,
        -sub,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        1e-200,
        -1e-20,
        7.4e-9,
    ] {
        assert_eq!(bits(sincos(x)), bits((x, 1.0)), "sincos({x:e})");
    }
    // NaN and inf give NaN (so a diverging state stays non-finite); huge values are libm's.
    for x in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sincos(x);
        assert!(s.is_nan() && c.is_nan(), "sincos({x}) = ({s}, {c})");
    }
    for x in [SINCOS_FAST_MAX, 1e6 * PI, 1e22, f64::MAX, -f64::MAX] {
        assert_eq!(bits(sincos(x)), bits(libm::sincos(x)), "sincos({x:e})");
    }
    // Near multiples of pi/2: the closest doubles below 2^21 (the reduction's hardest cases),
    // and k pi/2 for large k.
    for x in [
        45.553093477052,
        91.106186954104,
        2915.397982531328,
        321307.9594422229,
        642615.9188844458,
        46066.74387591393,
        FRAC_PI_2,
        PI,
        4.71238898038469,
        2.0 * PI,
    ] {
        for y in around(x, 3).chain(around(-x, 3)) {
            assert!(
                ulps(sin_pair(y).0, sin_pair(y).1) <= 1 && ulps(cos_pair(y).0, cos_pair(y).1) <= 1,
                "sincos({y:e})"
            );
        }
    }
    // sin(45.553093477052) is 2^-60.5 times cos: the relative error must stay below an ulp.
    let (s, _) = sincos(45.553093477052);
    assert_eq!(s.to_bits(), libm::sincos(45.553093477052).0.to_bits());
    for k in [1_000_u32, 100_003, 400_000, 600_001, 667_000] {
        let x = k as f64 * FRAC_PI_2;
        assert!(
            ulps(sin_pair(x).0, sin_pair(x).1) <= 1 && ulps(cos_pair(x).0, cos_pair(x).1) <= 1,
            "sincos({k} pi/2)"
        );
    }

    // tanh: signed zeros, subnormals, tiny, saturation, inf, NaN.
    assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    for x in [sub, -sub, f64::MIN_POSITIVE, 1e-300, -1e-20, 1e-9] {
        assert_eq!(tanh(x).to_bits(), x.to_bits(), "tanh({x:e}) = x");
    }
    // The smallest double whose tanh rounds to 1 (mpmath: tanh(19.061547465398494) is below
    // 1 - 2^-54, tanh(19.061547465398498) above), independent of the module's constant.
    let (below, sat) = (19.061547465398494, 19.061547465398498);
    assert_eq!(TANH_SATURATION, sat);
    assert_eq!(tanh(sat), 1.0);
    assert_eq!(tanh(-sat), -1.0);
    assert_eq!(
        tanh(below),
        1.0 - f64::EPSILON / 2.0,
        "tanh just below saturation is 1 - 2^-53"
    );
    for x in [20.0, 1e4, 1e300, f64::MAX, f64::INFINITY] {
        assert_eq!(tanh(x), 1.0, "tanh({x:e})");
        assert_eq!(tanh(-x), -1.0, "tanh({:e})", -x);
        assert_eq!(tanh(x), libm::tanh(x));
    }
    assert!(tanh(f64::NAN).is_nan() && tanh(-f64::NAN).is_nan());

    // exp: exactly 1 at zero, 0 far below, inf above, libm's subnormals.
    assert_eq!(exp(0.0).to_bits(), 1.0f64.to_bits());
    assert_eq!(exp(-0.0).to_bits(), 1.0f64.to_bits());
    assert_eq!(
        exp(1.0),
        std::f64::consts::E,
        "e, correctly rounded (libm is 1 ulp above)"
    );
    assert_eq!(exp(f64::NEG_INFINITY).to_bits(), 0.0f64.to_bits());
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    assert!(exp(f64::NAN).is_nan());
    for x in [-746.0, -1e3, -6e4, -1e300, -f64::MAX] {
        assert_eq!(exp(x).to_bits(), 0.0f64.to_bits(), "exp({x:e})");
    }
    assert!(exp(-745.1) > 0.0 && exp(-745.2) == 0.0);
    assert!(exp(709.78).is_finite() && exp(709.79) == f64::INFINITY);
    for x in [
        -708.0,
        -707.9999999999999,
        708.0,
        -0.0625,
        0.0625,
        1e-300,
        -1e-300,
        sub,
        -745.1332191019411,
        -745.1332191019412,
        709.782712893384,
        709.7827128933841,
    ] {
        assert!(ulps(exp(x), libm::exp(x)) <= 1, "exp({x:e})");
    }
    assert_eq!(exp(sub), 1.0);
}

#[wasm_bindgen_test(unsupported = test)]
fn identities_symmetry_and_monotonicity() {
    let n = 50_000 * DENSITY;
    // sin^2 + cos^2 = 1 within rounding, sin odd and cos even bit for bit.
    let mut worst: f64 = 0.0;
    for x in linspace(-30.0, 30.0, n).chain(linspace(-6e5, 6e5, n / 10)) {
        let (s, c) = sincos(x);
        worst = worst.max((s * s + c * c - 1.0).abs());
        let (sm, cm) = sincos(-x);
        assert_eq!(
            (sm.to_bits(), cm.to_bits()),
            ((-s).to_bits(), c.to_bits()),
            "sincos(-x) = (-sin x, cos x) at {x:e}"
        );
    }
    assert!(
        worst <= 4.0 * f64::EPSILON,
        "sin^2 + cos^2 - 1 up to {worst:e}"
    );
    // sin increasing and cos decreasing on [0, pi/2]; tanh and exp non-decreasing, also across
    // the switches between their methods.
    let nondecreasing = |name: &str, xs: &mut dyn Iterator<Item = f64>, f: &dyn Fn(f64) -> f64| {
        let mut prev = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for x in xs {
            let y = f(x);
            assert!(
                y >= prev.1,
                "{name} decreases between {:e} and {x:e}: {:e} > {y:e}",
                prev.0,
                prev.1
            );
            prev = (x, y);
        }
    };
    nondecreasing("sin", &mut linspace(0.0, FRAC_PI_2, n), &|x| sincos(x).0);
    nondecreasing("-cos", &mut linspace(0.0, FRAC_PI_2, n), &|x| -sincos(x).1);
    nondecreasing("tanh", &mut linspace(-20.0, 20.0, n), &tanh);
    nondecreasing("exp", &mut linspace(-750.0, 710.0, n), &exp);
    for e in [0.125, 3.0, TANH_SATURATION] {
        nondecreasing("tanh", &mut around(e, 5000), &tanh);
    }
    for e in [-EXP_FAST_MAX, -0.0625, 0.0625, EXP_FAST_MAX] {
        nondecreasing("exp", &mut around(e, 5000), &exp);
    }
    for e in [FRAC_PI_4, -FRAC_PI_4, 1e-8, 7.450580596923828e-9] {
        nondecreasing("sin on [-pi/2, pi/2]", &mut around(e, 5000), &|x| {
            sincos(x).0
        });
    }
    // Odd symmetry of tanh, bit for bit.
    for x in linspace(-25.0, 25.0, n) {
        assert_eq!(
            tanh(-x).to_bits(),
            (-tanh(x)).to_bits(),
            "tanh(-x) = -tanh(x) at {x:e}"
        );
    }
    // exp(a) exp(-a) = 1 within rounding.
    for x in linspace(-700.0, 700.0, n / 10) {
        let p = exp(x) * exp(-x);
        assert!(
            (p - 1.0).abs() <= 4.0 * f64::EPSILON,
            "exp({x:e}) exp(-x) = {p:e}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// exact bits on every target

/// Outputs of the three functions at fixed points, as bits, computed once natively. A change of a
/// polynomial, of the evaluation order, or an FMA changes some of them.
#[wasm_bindgen_test(unsupported = test)]
fn pinned_output_bits() {
    // (x, sin bits, cos bits): both reductions (ladder, general), the hardest near-multiple of
    // pi/2 (cos 45.553093477052 = -6.2e-19) and the loop's large w t.
    let sc: [(f64, u64, u64); 7] = [
        (0.5, 0x3fdeaee8744b05f0, 0x3fec1528065b7d50),
        (-1.7, 0xbfefbbb7d72f98b6, 0xbfc07df9f4a26c86),
        (2.9, 0x3fce9fb8d64830e3, 0xbfef1216dba340c9),
        (10.0, 0xbfe1689ef5f34f52, 0xbfead9ac890c6b1f),
        (45.553093477052, 0x3ff0000000000000, 0xbc26d61b58c99c43),
        (600000.1234, 0xbfb74c9668f254c5, 0x3fefde00514e3f17),
        (314159.2653589793, 0xbdc2ab89826c3c3b, 0x3ff0000000000000),
    ];
    // Each of tanh's methods: polynomial, double-double quotient, plain formula.
    let th: [(f64, u64); 8] = [
        (1e-3, 0x3f50624d77516ce2),
        (0.1, 0x3fb983d7795f413a),
        (0.2, 0x3fc9439830b3a590),
        (1.0, 0x3fe85efab514f394),
        (2.5, 0x3fef9258260a71c2),
        (5.0, 0x3fefff419668df11),
        (19.0, 0x3fefffffffffffff),
        (-0.7, 0xbfe356fb17af2e91),
    ];
    // exp's small polynomial, the table method from subnormal-adjacent to huge, the zero.
    let ex: [(f64, u64); 8] = [
        (-0.05, 0x3fee7078b0a726a6),
        (-1e-3, 0x3feff7cfe56f1a9e),
        (0.3, 0x3ff599058c8c1a96),
        (-5.0, 0x3f7b993fe00d5376),
        (100.0, 0x48f3494a9b171bf5),
        (-700.0, 0x00d14f2b0fb9307f),
        (699.5, 0x7f01f0df6d72215e),
        (-3000.0, 0x0000000000000000),
    ];
    for (x, s, c) in sc {
        let (gs, gc) = sincos(x);
        assert_eq!(
            (gs.to_bits(), gc.to_bits()),
            (s, c),
            "sincos({x:e}) = ({gs:e}, {gc:e}), bits (0x{:016x}, 0x{:016x})",
            gs.to_bits(),
            gc.to_bits()
        );
    }
    for (x, want) in th {
        let got = tanh(x);
        assert_eq!(
            got.to_bits(),
            want,
            "tanh({x:e}) = {got:e}, bits 0x{:016x}",
            got.to_bits()
        );
    }
    for (x, want) in ex {
        let got = exp(x);
        assert_eq!(
            got.to_bits(),
            want,
            "exp({x:e}) = {got:e}, bits 0x{:016x}",
            got.to_bits()
        );
    }
}

/// One hash over the bits of every output on a fixed grid, computed natively; the same test on
/// wasm32 (Node, Chromium) proves the targets agree bit for bit.
#[wasm_bindgen_test(unsupported = test)]
fn cross_target_hash() {
    // Every method of each function, densely: the ladder and the general reduction, tanh's
    // three methods, exp's polynomial and table (and its fallback).
    let sincos_bits = fnv(linspace(-12.0, 12.0, 200_000)
        .chain(linspace(-1.1e6, 1.1e6, 50_000))
        .flat_map(|x| {
            let (s, c) = sincos(x);
            [s, c]
        }));
    let tanh_bits = fnv(linspace(-25.0, 25.0, 100_000)
        .chain(linspace(0.125, 3.0, 100_000))
        .chain(linspace(3.0, 19.1, 100_000))
        .chain(logspace(1e-310, 1e3, 10_000))
        .map(tanh));
    let exp_bits = fnv(linspace(-750.0, 712.0, 100_000)
        .chain(linspace(-1.0, 1.0, 100_000))
        .chain(linspace(-0.0625, 0.0625, 50_000))
        .map(exp));
    let got = [sincos_bits, tanh_bits, exp_bits];
    let want: [u64; 3] = [0x90042b0420587a5b, 0x1b6b6ec6110a7f16, 0x9bd04e5c151056e8];
    assert_eq!(
        got, want,
        "output bits changed: [0x{:016x}, 0x{:016x}, 0x{:016x}]",
        got[0], got[1], got[2]
    );
}
