//! Deterministic, fast `sincos`, `tanh` and `exp` for the simulation's hot loop.
//!
//! The loop evaluates `sincos` three times (the two joint angles and the trajectory phase `w t`),
//! `tanh` twice (the smoothed Coulomb friction `tanh(qd / v_s)`) and `exp` once (the decay
//! `exp(-beta t)`) per closed-loop evaluation. These versions are faster than the general-purpose
//! [`libm`] ones on the loop's arguments, and give the same bits on every target: they use only
//! `+`, `-`, `*`, `/` on `f64`, comparisons, and exact bit operations (`abs`, `copysign`, integer
//! reads of an already rounded value, adding to the exponent field); never `mul_add`, never `std`'s
//! transcendental functions. Rust never contracts `a * b + c` into a fused multiply-add, so native
//! x86_64 and wasm32 (Node, browsers) round every operation identically. Outside each fast range
//! the functions call [`libm`], which is itself deterministic across targets.
//!
//! ## Accuracy
//!
//! Errors in ulps of the exact result, measured against 256-bit mpmath values on 3.4 million
//! random points: `tests/data/fastmath_ref.py sweep 200000 777` and `... 4242` (which add the
//! arguments closest to multiples of pi/2 and dense method boundaries), checked by the ignored
//! test `sweep` of `tests/fastmath.rs`. They are measured bounds, not proofs. The default tests
//! assert them on every target on 1,237 compiled-in reference points that include the worst cases
//! found, and the distance to libm on dense grids.
//!
//! | function | fast path | max error | libm's own max error | distance to libm | fallback |
//! |---|---|---|---|---|---|
//! | [`sincos`] | -2^20 < x < 2^20 | 0.762 ulp | 0.767 ulp | at most 1 ulp | `libm::sincos` |
//! | [`tanh`] | every x | 0.517 ulp | 2.17 ulp | at most 2 ulp (1 outside [1/32, 0.2554]) | none |
//! | [`exp`] | -700 <= x <= 700 | 0.533 ulp | 0.856 ulp | at most 1 ulp | `libm::exp`; 0 below -746 |
//!
//! libm's tanh is not within 1 ulp: musl's `expm1(-2x)` formula loses up to 2.17 ulp in
//! [1/32, 0.2554], so there the two can differ by 2 ulp while this one stays within 0.517 ulp.
//! Outside the fast ranges the results are libm's, bit for bit.
//!
//! NaN gives NaN and `±inf` behaves as in libm (`sincos(±inf)` is NaN, `tanh(±inf) = ±1`,
//! `exp(-inf) = 0`, `exp(inf) = inf`), so a diverging run still ends in a non-finite state.
//!
//! The sine and cosine reuse fdlibm's polynomials and argument reduction (FreeBSD msun, through the
//! `libm` crate), evaluated with shorter dependency chains:
//!
//! ```text
//! Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//! Developed at SunPro, a Sun Microsystems, Inc. business.
//! Permission to use, copy, modify, and distribute this software is freely granted, provided
//! that this notice is preserved.
//! ```
//!
//! `exp` is Tang's table method (`2^(k/128)` from a 128-entry table with a correction term, as in
//! ARM's optimized-routines); its table, the `ln 2 / 128` split and the `tanh` polynomial come from
//! `tests/data/fastmath_ref.py tables`.

// ---------------------------------------------------------------------------------------------
// sincos
// ---------------------------------------------------------------------------------------------

/// [`sincos`] computes `|x| < SINCOS_FAST_MAX` (2^20 rad, about 1.05e6) itself, and calls
/// `libm::sincos` beyond: fdlibm's three-part Cody-Waite reduction is exact enough up to
/// `2^20 pi/2`, and the loop's arguments (`|q|` of a sane run, `w t <= 1000 * 600`) are below.
pub const SINCOS_FAST_MAX: f64 = 1_048_576.0;

/// `2^-27`: below it `sin x` rounds to `x` and `cos x` to 1.
const TINY: f64 = f64::from_bits(0x3E40_0000_0000_0000);
/// `1.5 * 2^52`: adding and subtracting it rounds to an integer (ties to even).
const TOINT: f64 = 6_755_399_441_055_744.0;
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
// pi/2 in three 33-bit parts and their tails (fdlibm): PIO2_1 + PIO2_1T to 85 bits,
// PIO2_1 + PIO2_2 + PIO2_2T to 118 bits, PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T to 151 bits.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// `2^-16` and `2^-49`: the reduced argument is so much smaller than `x` that the next part of
/// pi/2 is needed (fdlibm's exponent tests, as a product).
const TWO_M16: f64 = f64::from_bits(0x3EF0_0000_0000_0000);
const TWO_M49: f64 = f64::from_bits(0x3CE0_0000_0000_0000);

// sin x ~ x + S1 x^3 + ... + S6 x^13 and cos x ~ 1 - x^2/2 + C1 x^4 + ... + C6 x^14 on
// [-pi/4, pi/4] (fdlibm's minimax polynomials).
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// `(sin x, cos x)`, rad.
///
/// **Accuracy**: at most 0.762 ulp (measured; the tests assert 0.77) from the exact values for
/// `|x| < 2^20`, about libm's own 0.767 ulp, and within 1 ulp of `libm::sincos` (equal bits for
/// 99.8% of arguments); beyond, exactly `libm::sincos`.
///
/// **Method**: `x = n pi/2 + y` with `|y| <= pi/4` as a double-double `y0 + y1`: for
/// `|x| <= 9 pi/4` (joint angles) `n` follows from the magnitude and one exact step with a
/// constant multiple of pi/2 reduces (as fdlibm does), elsewhere `n = round(x 2/pi)` and two or
/// three parts of pi/2 are subtracted as the cancellation requires. The closest double to a
/// multiple of pi/2 below 2^21 is 45.553093477052 (`|y| = 2^-60.5`); 151 bits of pi/2 leave
/// `y` exact to more than 2^-70 relative there. Then fdlibm's polynomials on `[-pi/4, pi/4]`,
/// evaluated in Estrin's scheme (shorter dependency chains than Horner), and the quadrant.
///
/// **Special values**: `sincos(±0) = (±0, 1)`, subnormals `(x, 1)`; NaN and `±inf` give
/// `(NaN, NaN)` (through libm).
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    let ax = x.abs();
    if ax <= core::f64::consts::FRAC_PI_4 {
        if ax < TINY {
            return (x, 1.0);
        }
        return kernel(x);
    }
    let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    let (n, y0, y1) = if ix <= 0x401c_463b && (ix & 0xf_ffff) != 0x9_21fb && ix != 0x4012_d97c {
        // |x| <= 9 pi/4 (high word), and not near pi/2, pi, 3 pi/2 or 2 pi, where one step
        // would cancel too much: n is fixed by the magnitude, x - n PIO2_1 is exact (Sterbenz).
        let (n, p, pt) = if ix <= 0x4002_d97c {
            (1, PIO2_1, PIO2_1T)
        } else if ix <= 0x400f_6a7a {
            (2, 2.0 * PIO2_1, 2.0 * PIO2_1T)
        } else if ix <= 0x4015_fdbc {
            (3, 3.0 * PIO2_1, 3.0 * PIO2_1T)
        } else {
            (4, 4.0 * PIO2_1, 4.0 * PIO2_1T)
        };
        if x > 0.0 {
            let z = x - p;
            let y0 = z - pt;
            (n, y0, (z - y0) - pt)
        } else {
            let z = x + p;
            let y0 = z + pt;
            (-n, y0, (z - y0) + pt)
        }
    } else if ax < SINCOS_FAST_MAX {
        reduce_medium(x, ax)
    } else {
        // Large, infinite or NaN: libm's Payne-Hanek reduction (and NaN for inf and NaN).
        return libm::sincos(x);
    };
    let (s, c) = kernel_tail(y0, y1);
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `x = n pi/2 + y0 + y1` for `|x| < 2^20` (fdlibm's medium case): returns `(n, y0, y1)`.
#[inline(always)]
fn reduce_medium(x: f64, ax: f64) -> (i32, f64, f64) {
    // n = round(x 2/pi): the integer sits in the low bits of t (|n| < 2^20 < 2^31).
    let t = x * INV_PIO2 + TOINT;
    let n = t.to_bits() as i32;
    let f_n = t - TOINT;
    let mut r = x - f_n * PIO2_1; // exact: f_n PIO2_1 has <= 53 bits, Sterbenz
    let mut w = f_n * PIO2_1T;
    let mut y0 = r - w; // good to 85 bits of x
    if y0.abs() < ax * TWO_M16 {
        let t = r;
        w = f_n * PIO2_2;
        r = t - w;
        w = f_n * PIO2_2T - ((t - r) - w);
        y0 = r - w; // good to 118 bits of x
        if y0.abs() < ax * TWO_M49 {
            let t = r;
            w = f_n * PIO2_3;
            r = t - w;
            w = f_n * PIO2_3T - ((t - r) - w);
            y0 = r - w; // good to 151 bits of x
        }
    }
    (n, y0, (r - y0) - w)
}

/// `(sin x, cos x)` for `2^-27 <= |x| <= pi/4`.
#[inline(always)]
fn kernel(x: f64) -> (f64, f64) {
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    let v = z * x;
    let rs = (S2 + z * S3) + z2 * (S4 + z * S5) + z4 * S6;
    let s = x + (v * S1 + v * (z * rs));
    let rc = (C1 + z * C2) + z2 * (C3 + z * C4) + z4 * (C5 + z * C6);
    // cos x = (1 - z/2) + z^2 rc, with the rounding error of 1 - z/2 added back.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z2 * rc);
    (s, c)
}

/// `(sin(x + y), cos(x + y))` for `|x| <= pi/4` (about) and `|y| <= ulp(x)/2`: first order in y,
/// `sin(x + y) ~ sin x + y (1 - x^2/2)`, `cos(x + y) ~ cos x - x y`.
#[inline(always)]
fn kernel_tail(x: f64, y: f64) -> (f64, f64) {
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    let hz = 0.5 * z;
    let v = z * x;
    let rs = (S2 + z * S3) + z2 * (S4 + z * S5) + z4 * S6;
    let s = x + (v * S1 + (v * (z * rs) + (y - hz * y)));
    let rc = (C1 + z * C2) + z2 * (C3 + z * C4) + z4 * (C5 + z * C6);
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + (z2 * rc - x * y));
    (s, c)
}

// ---------------------------------------------------------------------------------------------
// exp
// ---------------------------------------------------------------------------------------------

/// [`exp`] computes `|x| <= EXP_FAST_MAX` itself (results between 9.9e-305 and 1.0e304); below
/// -746 it returns 0 (as libm: `exp(x) < 2^-1076`), and otherwise calls `libm::exp` (subnormal and
/// near-subnormal results, overflow, `±inf`, NaN). Below -700 the correction `scale * tmp` would
/// itself be subnormal and lose up to 0.2 ulp of the result.
pub const EXP_FAST_MAX: f64 = 700.0;

/// Below this `exp` is +0 (libm returns 0 below -745.1332191019411).
const EXP_ZERO_BELOW: f64 = -746.0;
const SHIFT: f64 = TOINT;
/// 128 / ln 2.
const INV_LN2_N: f64 = f64::from_bits(0x4067_1547_652B_82FE);
/// ln 2 / 128 in two parts: 32 significant bits (so `k LN2_HI_N` is exact for `|k| < 2^21`),
/// then the rest.
const LN2_HI_N: f64 = f64::from_bits(0x3F76_2E42_FEE0_0000);
const LN2_LO_N: f64 = f64::from_bits(0x3D7A_39EF_3579_3C76);
// exp(r) - 1 ~ r + r^2/2 + r^3/6 + r^4/24 + r^5/120 for |r| <= ln2/256 (truncation 2^-60.7
// relative).
const E3: f64 = 1.0 / 6.0;
const E4: f64 = 1.0 / 24.0;
const E5: f64 = 1.0 / 120.0;
/// Below this `|x|`, `exp` is its Taylor polynomial to degree 10 (truncation 2^-69 relative)
/// without reduction: a shorter dependency chain for the loop's `exp(-beta t)` near 0.
const EXP_SMALL: f64 = 0.0625;
const E6: f64 = 1.0 / 720.0;
const E7: f64 = 1.0 / 5040.0;
const E8: f64 = 1.0 / 40320.0;
const E9: f64 = 1.0 / 362880.0;
const E10: f64 = 1.0 / 3628800.0;

/// 2^(i/128) = H (1 + T): `(T bits, H bits)`, i = 0..127 (`tests/data/fastmath_ref.py tables`).
const EXP_TABLE: [(u64, u64); 128] = [
    (0x0000000000000000, 0x3ff0000000000000),
    (0x3c9b3b4f1a88bf6e, 0x3ff0163da9fb3335),
    (0xbc7160139cd8dc5d, 0x3ff02c9a3e778061),
    (0xbc905e7a108766d1, 0x3ff04315e86e7f85),
    (0x3c8cd2523567f613, 0x3ff059b0d3158574),
    (0xbc8bce8023f98efa, 0x3ff0706b29ddf6de),
    (0x3c60f74e61e6c861, 0x3ff0874518759bc8),
    (0x3c90a3e45b33d399, 0x3ff09e3ecac6f383),
    (0x3c979aa65d837b6d, 0x3ff0b5586cf9890f),
    (0x3c8eb51a92fdeffc, 0x3ff0cc922b7247f7),
    (0x3c3ebe3d702f9cd1, 0x3ff0e3ec32d3d1a2),
    (0xbc6a033489906e0b, 0x3ff0fb66affed31b),
    (0xbc9556522a2fbd0e, 0x3ff11301d0125b51),
    (0xbc5080ef8c4eea55, 0x3ff12abdc06c31cc),
    (0xbc91c923b9d5f416, 0x3ff1429aaea92de0),
    (0x3c80d3e3e95c55af, 0x3ff15a98c8a58e51),
    (0xbc801b15eaa59348, 0x3ff172b83c7d517b),
    (0xbc8f1ff055de323d, 0x3ff18af9388c8dea),
    (0x3c8b898c3f1353bf, 0x3ff1a35beb6fcb75),
    (0xbc96d99c7611eb26, 0x3ff1bbe084045cd4),
    (0x3c9aecf73e3a2f60, 0x3ff1d4873168b9aa),
    (0xbc8fe782cb86389d, 0x3ff1ed5022fcd91d),
    (0x3c8a6f4144a6c38d, 0x3ff2063b88628cd6),
    (0x3c807a05b0e4047d, 0x3ff21f49917ddc96),
    (0x3c968efde3a8a894, 0x3ff2387a6e756238),
    (0x3c875e18f274487d, 0x3ff251ce4fb2a63f),
    (0x3c80472b981fe7f2, 0x3ff26b4565e27cdd),
    (0xbc96b87b3f71085e, 0x3ff284dfe1f56381),
    (0x3c82f7e16d09ab31, 0x3ff29e9df51fdee1),
    (0xbc3d219b1a6fbffa, 0x3ff2b87fd0dad990),
    (0x3c8b3782720c0ab4, 0x3ff2d285a6e4030b),
    (0x3c6e149289cecb8f, 0x3ff2ecafa93e2f56),
    (0x3c834d754db0abb6, 0x3ff306fe0a31b715),
    (0x3c864201e2ac744c, 0x3ff32170fc4cd831),
    (0x3c8fdd395dd3f84a, 0x3ff33c08b26416ff),
    (0xbc86a3803b8e5b04, 0x3ff356c55f929ff1),
    (0xbc924aedcc4b5068, 0x3ff371a7373aa9cb),
    (0xbc9907f81b512d8e, 0x3ff38cae6d05d866),
    (0xbc71d1e83e9436d2, 0x3ff3a7db34e59ff7),
    (0xbc991919b3ce1b15, 0x3ff3c32dc313a8e5),
    (0x3c859f48a72a4c6d, 0x3ff3dea64c123422),
    (0xbc9312607a28698a, 0x3ff3fa4504ac801c),
    (0xbc58a78f4817895b, 0x3ff4160a21f72e2a),
    (0xbc7c2c9b67499a1b, 0x3ff431f5d950a897),
    (0x3c4363ed60c2ac11, 0x3ff44e086061892d),
    (0x3c9666093b0664ef, 0x3ff46a41ed1d0057),
    (0x3c6ecce1daa10379, 0x3ff486a2b5c13cd0),
    (0x3c93ff8e3f0f1230, 0x3ff4a32af0d7d3de),
    (0x3c7690cebb7aafb0, 0x3ff4bfdad5362a27),
    (0x3c931dbdeb54e077, 0x3ff4dcb299fddd0d),
    (0xbc8f94340071a38e, 0x3ff4f9b2769d2ca7),
    (0xbc87deccdc93a349, 0x3ff516daa2cf6642),
    (0xbc78dec6bd0f385f, 0x3ff5342b569d4f82),
    (0xbc861246ec7b5cf6, 0x3ff551a4ca5d920f),
    (0x3c93350518fdd78e, 0x3ff56f4736b527da),
    (0x3c7b98b72f8a9b05, 0x3ff58d12d497c7fd),
    (0x3c9063e1e21c5409, 0x3ff5ab07dd485429),
    (0x3c34c7855019c6ea, 0x3ff5c9268a5946b7),
    (0x3c9432e62b64c035, 0x3ff5e76f15ad2148),
    (0xbc8ce44a6199769f, 0x3ff605e1b976dc09),
    (0xbc8c33c53bef4da8, 0x3ff6247eb03a5585),
    (0xbc845378892be9ae, 0x3ff6434634ccc320),
    (0xbc93cedd78565858, 0x3ff6623882552225),
    (0x3c5710aa807e1964, 0x3ff68155d44ca973),
    (0xbc93b3efbf5e2228, 0x3ff6a09e667f3bcd),
    (0xbc6a12ad8734b982, 0x3ff6c012750bdabf),
    (0xbc6367efb86da9ee, 0x3ff6dfb23c651a2f),
    (0xbc80dc3d54e08851, 0x3ff6ff7df9519484),
    (0xbc781f647e5a3ecf, 0x3ff71f75e8ec5f74),
    (0xbc86ee4ac08b7db0, 0x3ff73f9a48a58174),
    (0xbc8619321e55e68a, 0x3ff75feb564267c9),
    (0x3c909ccb5e09d4d3, 0x3ff780694fde5d3f),
    (0xbc7b32dcb94da51d, 0x3ff7a11473eb0187),
    (0x3c94ecfd5467c06b, 0x3ff7c1ed0130c132),
    (0x3c65ebe1abd66c55, 0x3ff7e2f336cf4e62),
    (0xbc88a1c52fb3cf42, 0x3ff80427543e1a12),
    (0xbc9369b6f13b3734, 0x3ff82589994cce13),
    (0xbc805e843a19ff1e, 0x3ff8471a4623c7ad),
    (0xbc94d450d872576e, 0x3ff868d99b4492ed),
    (0x3c90ad675b0e8a00, 0x3ff88ac7d98a6699),
    (0x3c8db72fc1f0eab4, 0x3ff8ace5422aa0db),
    (0xbc65b6609cc5e7ff, 0x3ff8cf3216b5448c),
    (0x3c7bf68359f35f44, 0x3ff8f1ae99157736),
    (0xbc93091fa71e3d83, 0x3ff9145b0b91ffc6),
    (0xbc5da9b88b6c1e29, 0x3ff93737b0cdc5e5),
    (0xbc6c23f97c90b959, 0x3ff95a44cbc8520f),
    (0xbc92434322f4f9aa, 0x3ff97d829fde4e50),
    (0xbc85ca6cd7668e4b, 0x3ff9a0f170ca07ba),
    (0x3c71affc2b91ce27, 0x3ff9c49182a3f090),
    (0x3c6dd235e10a73bb, 0x3ff9e86319e32323),
    (0xbc87c50422622263, 0x3ffa0c667b5de565),
    (0x3c8b1c86e3e231d5, 0x3ffa309bec4a2d33),
    (0xbc91bbd1d3bcbb15, 0x3ffa5503b23e255d),
    (0x3c90cc319cee31d2, 0x3ffa799e1330b358),
    (0x3c8469846e735ab3, 0x3ffa9e6b5579fdbf),
    (0xbc82dfcd978e9db4, 0x3ffac36bbfd3f37a),
    (0x3c8c1a7792cb3387, 0x3ffae89f995ad3ad),
    (0xbc907b8f4ad1d9fa, 0x3ffb0e07298db666),
    (0xbc55c3d956dcaeba, 0x3ffb33a2b84f15fb),
    (0xbc90a40e3da6f640, 0x3ffb59728de5593a),
    (0xbc68d6f438ad9334, 0x3ffb7f76f2fb5e47),
    (0xbc91eee26b588a35, 0x3ffba5b030a1064a),
    (0x3c74ffd70a5fddcd, 0x3ffbcc1e904bc1d2),
    (0xbc91bdfbfa9298ac, 0x3ffbf2c25bd71e09),
    (0x3c736eae30af0cb3, 0x3ffc199bdd85529c),
    (0x3c8ee3325c9ffd94, 0x3ffc40ab5fffd07a),
    (0x3c84e08fd10959ac, 0x3ffc67f12e57d14b),
    (0x3c63cdaf384e1a67, 0x3ffc8f6d9406e7b5),
    (0x3c676b2c6c921968, 0x3ffcb720dcef9069),
    (0xbc808a1883ccb5d2, 0x3ffcdf0b555dc3fa),
    (0xbc8fad5d3ffffa6f, 0x3ffd072d4a07897c),
    (0xbc900dae3875a949, 0x3ffd2f87080d89f2),
    (0x3c74a385a63d07a7, 0x3ffd5818dcfba487),
    (0xbc82919e2040220f, 0x3ffd80e316c98398),
    (0x3c8e5a50d5c192ac, 0x3ffda9e603db3285),
    (0x3c843a59ac016b4b, 0x3ffdd321f301b460),
    (0xbc82d52107b43e1f, 0x3ffdfc97337b9b5f),
    (0xbc892ab93b470dc9, 0x3ffe264614f5a129),
    (0x3c74b604603a88d3, 0x3ffe502ee78b3ff6),
    (0x3c83c5ec519d7271, 0x3ffe7a51fbc74c83),
    (0xbc8ff7128fd391f0, 0x3ffea4afa2a490da),
    (0xbc8dae98e223747d, 0x3ffecf482d8e67f1),
    (0x3c8ec3bc41aa2008, 0x3ffefa1bee615a27),
    (0x3c842b94c3a9eb32, 0x3fff252b376bba97),
    (0x3c8a64a931d185ee, 0x3fff50765b6e4540),
    (0xbc8e37bae43be3ed, 0x3fff7bfdad9cbe14),
    (0x3c77893b4d91cd9d, 0x3fffa7c1819e90d8),
    (0x3c5305c14160cc89, 0x3fffd3c22b8f71f1),
];

/// `exp(x) = scale (1 + tmp)` for `|x| <= 700`: `scale = 2^(k/128)` exactly (`H` of the table
/// times `2^e`), `|tmp| < 0.0028` (the table's `T` plus `exp(r) - 1`).
#[inline(always)]
fn exp_parts(x: f64) -> (f64, f64) {
    // k = round(x 128/ln2) in the low bits of t: k = 128 e + i, two's complement.
    let t = x * INV_LN2_N + SHIFT;
    let k = t.to_bits();
    let kd = t - SHIFT;
    // r = x - k ln2/128, |r| <= ln2/256 (and a hair): the first subtraction is exact.
    let r = (x - kd * LN2_HI_N) - kd * LN2_LO_N;
    let (tail, h) = EXP_TABLE[(k & 127) as usize];
    // (k >> 7) << 52 keeps e (mod 2^12) in the exponent field; the bits of SHIFT above bit 51
    // shift out, and the wrapping addition of a negative e lowers the exponent.
    let scale = f64::from_bits(h.wrapping_add((k >> 7) << 52));
    let r2 = r * r;
    let tmp = f64::from_bits(tail) + r + r2 * (0.5 + r * E3) + r2 * r2 * (E4 + r * E5);
    (scale, tmp)
}

/// `e^x`.
///
/// **Accuracy**: at most 0.533 ulp (measured; the tests assert 0.54) from the exact value for
/// `|x| <= 700` (0.508 ulp from the table, 0.533 from the polynomial near 0; libm's own error is up
/// to 0.856 ulp), so within 1 ulp of `libm::exp`; `exp(0) = 1` exactly. Outside, the bits of
/// `libm::exp`: +0 below -746, subnormal results between -745.13 and -708.4 (libm rounds them
/// within 1 ulp of the subnormal spacing), `+inf` above 709.78.
///
/// **Method**: for `|x| < 1/16` (the loop's `exp(-beta t)` at small `beta t`) the Taylor
/// polynomial of degree 10, `1 + (x + x^2 P(x))`; otherwise `x = k ln2/128 + r`,
/// `e^x = 2^(k/128) e^r` with `2^(i/128)` from a table (as a double plus a relative correction)
/// and a degree-5 polynomial for `e^r - 1`, `|r| <= ln2/256`; the scaling by `2^e` is an addition
/// to the exponent bits.
///
/// **Special values**: NaN gives NaN, `exp(-inf) = 0`, `exp(inf) = inf` (through libm).
#[inline]
pub fn exp(x: f64) -> f64 {
    let ax = x.abs();
    if ax < EXP_SMALL {
        let x2 = x * x;
        let x4 = x2 * x2;
        let p = (0.5 + x * E3)
            + x2 * (E4 + x * E5)
            + x4 * ((E6 + x * E7) + x2 * (E8 + x * E9))
            + x4 * x4 * E10;
        return 1.0 + (x + x2 * p);
    }
    if ax <= EXP_FAST_MAX {
        let (scale, tmp) = exp_parts(x);
        return scale + scale * tmp;
    }
    if x < EXP_ZERO_BELOW {
        return 0.0;
    }
    libm::exp(x)
}

// ---------------------------------------------------------------------------------------------
// tanh
// ---------------------------------------------------------------------------------------------

/// Below this `tanh` is the odd polynomial.
const TANH_SMALL: f64 = 0.125;
/// From here up the plain `1 - 2 / (e^2x + 1)` is accurate enough (its error, about
/// `3 * 2 / (e^2x + 1)` ulp, is below 0.015 ulp for `x >= 3`).
const TANH_PLAIN: f64 = 3.0;
/// The smallest double with `tanh(x) > 1 - 2^-54`: from here up `tanh` rounds to 1
/// (19.061547465398498).
pub const TANH_SATURATION: f64 = f64::from_bits(0x4033_0FC1_931F_09CA);
// tanh x = x + x z P(z), z = x^2, |x| < 1/8: near-minimax fit, error 1e-17 (relative 2^-62).
const TANH_P0: f64 = f64::from_bits(0xBFD5_5555_5555_5555);
const TANH_P1: f64 = f64::from_bits(0x3FC1_1111_1111_0A7C);
const TANH_P2: f64 = f64::from_bits(0xBFAB_A1BA_1B54_E397);
const TANH_P3: f64 = f64::from_bits(0x3F96_64F3_E418_C74A);
const TANH_P4: f64 = f64::from_bits(0xBF82_2644_D5CB_6DF3);
const TANH_P5: f64 = f64::from_bits(0x3F6C_DFCE_ABB1_3934);
/// `2^27 + 1`: Veltkamp's splitter, `hi = c - (c - a)` with `c = SPLIT a` keeps 26 bits of `a`.
const SPLIT: f64 = 134_217_729.0;

/// `tanh x`.
///
/// **Accuracy**: at most 0.517 ulp (measured; the tests assert 0.52) from the exact value for every
/// `x`, so at most 1 ulp from the correctly rounded tanh. libm's own error reaches 2.17 ulp (near
/// 0.23; musl documents 2 ulp in [0.1, 0.26]), so this tanh is within 2 ulp of `libm::tanh` in
/// [1/32, 0.2554] and within 1 ulp elsewhere (equal bits from 3 up, but for 1 in 10^4).
///
/// **Method** (on `a = |x|`, then the sign of `x`, so `tanh(-x) = -tanh(x)` exactly):
/// - `a < 1/8`: `a + a z P(z)` with `z = a^2`, a degree-5 polynomial (so `tanh x = x` for tiny
///   and subnormal `x`);
/// - `1/8 <= a < 3`: `(1 - F) / (1 + F)` with `F = e^-2a` from [`exp`]'s parts; numerator and
///   denominator as double-doubles and the quotient corrected once with an exact residual
///   (26-bit Veltkamp halves), since the plain formula would lose up to 1 ulp;
/// - `3 <= a < 19.0615`: `1 - 2 / (e^2a + 1)`;
/// - `a >= 19.061547465398498` ([`TANH_SATURATION`], where `tanh` rounds to 1): exactly 1.
///
/// **Special values**: `tanh(±0) = ±0`, `tanh(±inf) = ±1`, NaN gives NaN.
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    let t = if a < TANH_SMALL {
        let z = a * a;
        let z2 = z * z;
        let p = (TANH_P0 + z * TANH_P1)
            + z2 * (TANH_P2 + z * TANH_P3)
            + z2 * z2 * (TANH_P4 + z * TANH_P5);
        a + a * z * p
    } else if a < TANH_PLAIN {
        tanh_mid(a)
    } else if a < TANH_SATURATION {
        let (scale, tmp) = exp_parts(2.0 * a);
        1.0 - 2.0 / ((scale + scale * tmp) + 1.0)
    } else if a >= TANH_SATURATION {
        1.0
    } else {
        return x + x; // NaN
    };
    t.copysign(x)
}

/// `tanh a` for `1/8 <= a < 3`.
#[inline(always)]
fn tanh_mid(a: f64) -> f64 {
    // F = e^-2a = s (1 + tmp) = s + p, s exact, F in (0.0024, 0.78].
    let (s, tmp) = exp_parts(-2.0 * a);
    let p = s * tmp;
    // N = 1 - F and D = 1 + F as double-doubles (Fast2Sum: |1| >= s, then |1 -+ s| >> |p|).
    let n0 = 1.0 - s;
    let n0l = (1.0 - n0) - s;
    let d0 = 1.0 + s;
    let d0l = (1.0 - d0) + s;
    let cn = n0l - p;
    let nh = n0 + cn;
    let nl = (n0 - nh) + cn;
    let cd = d0l + p;
    let dh = d0 + cd;
    let dl = (d0 - dh) + cd;
    // q1 = N/D to 26 bits; N - q1 D exactly (q1 d_hi has <= 52 bits and cancels nh: Sterbenz);
    // then the correction.
    let rd = 1.0 / dh;
    let q = nh * rd;
    let cq = SPLIT * q;
    let q1 = cq - (cq - q);
    let cdh = SPLIT * dh;
    let d_hi = cdh - (cdh - dh);
    let d_lo = dh - d_hi;
    let rho = ((nh - q1 * d_hi) - q1 * d_lo) + (nl - q1 * dl);
    q1 + rho * rd
}
