//! Every lane operation of each implementation this CPU runs against [`Portable`], the
//! definition, on edge values and random ones (shift counts past 63 and negative, the
//! extremes of i32 and i64, zero for the leading-zero count), at four lanes and, for
//! [`super::Twice`], at eight against `Portable<8>`.

use super::{to_array, Portable, Twice, L8};

/// Every operation of `s` on lanes a, b and counts c, masks as lanes of -1 and 0.
#[inline(always)]
fn ops<S: L8>(s: S, a: &[i64; 8], b: &[i64; 8], c: &[i64; 8], bits: u8) -> Vec<[i64; 8]> {
    let (va, vb, vc) = (s.load(a), s.load(b), s.load(c));
    assert!(S::N <= 8, "the lanes of the cases");
    let m = |m: S::M| to_array(s, s.select(m, s.splat(-1), s.splat(0)));
    let small: [i32; 16] = std::array::from_fn(|k| (a[k % 8] as i32).wrapping_add(k as i32));
    let idx = s.and(va, s.splat(31));
    let table: [i32; 32] = std::array::from_fn(|k| (k as i32 - 16) * 0x0123_4567);
    let (ma, mb) = (s.gt(va, vb), s.mask(bits));
    vec![
        to_array(s, s.splat(a[3])),
        to_array(s, s.splat_dwords(small[5])),
        to_array(s, s.load_i32(&small)),
        to_array(s, s.add(va, vb)),
        to_array(s, s.sub(va, vb)),
        to_array(s, s.and(va, vb)),
        to_array(s, s.mul_i32(va, vb)),
        to_array(s, s.mul_u32(va, vb)),
        to_array(s, s.srli::<1>(va)),
        to_array(s, s.srli::<25>(va)),
        to_array(s, s.srli::<63>(va)),
        to_array(s, s.sll(va, vc)),
        to_array(s, s.srl(va, vc)),
        to_array(s, s.sign(va)),
        to_array(s, s.min(va, vb)),
        to_array(s, s.max(va, vb)),
        to_array(s, s.abs(va)),
        to_array(s, s.lzcnt(va)),
        to_array(s, s.lzcnt_in(s.load(&window(a, 0)), 0)),
        to_array(s, s.lzcnt_in(s.load(&window(a, 13)), 13)),
        to_array(s, s.lzcnt_in(s.load(&window(b, 31)), 31)),
        to_array(
            s,
            s.lzcnt_in2(s.load(&window(a, 13)), s.load(&window(b, 13)), 13)
                .1,
        ),
        to_array(
            s,
            s.lookup_top6(
                &std::array::from_fn(|k| (table[k % 32] as i64) << 20 ^ k as i64),
                va,
            ),
        ),
        // SAFETY: lanes of a 16-entry array from 4, then of a three-entry one with the
        // lanes from the fourth masked out (not read).
        to_array(s, unsafe { s.load_i32_masked(&small, 4, bits) }),
        to_array(s, unsafe { s.load_i32_masked(&small[..3], 0, bits & 0x7) }),
        // SAFETY: indices below 32, inside the table.
        to_array(s, unsafe { s.gather(&table, idx) }),
        // SAFETY: the lanes of mb hold indices below 31 (the others are not read).
        low_dwords(
            to_array(s, unsafe {
                s.gather_low(&table, s.and(va, s.splat(15)), mb)
            }),
            bits,
        ),
        low_dwords(
            to_array(s, unsafe {
                s.gather_low(&table[..17], s.and(va, s.splat(15)), mb)
            }),
            bits,
        ),
        [s.reduce_add(va); 8],
        m(ma),
        m(s.gt_u(va, vb)),
        m(s.lt(va, vb)),
        m(s.le(va, vb)),
        m(s.ge(va, vb)),
        to_array(s, s.select(mb, va, vb)),
        to_array(s, s.keep(mb, va)),
        to_array(s, s.inc_where(ma, va)),
        to_array(s, s.inc_where(mb, vb)),
        [s.bits(ma) as i64, s.bits(mb) as i64, 0, 0, 0, 0, 0, 0],
        m(mb),
        m(s.or(ma, mb)),
        m(s.and_m(ma, mb)),
        m(s.andnot(ma, mb)),
        m(s.not(ma)),
        m(s.opaque(ma)),
        [
            s.any(ma) as i64,
            s.all(ma) as i64,
            s.any(mb) as i64,
            s.all(mb) as i64,
            0,
            0,
            0,
            0,
        ],
    ]
}

/// `gather_low`'s defined part: the low dword of the lanes of `bits`, and the others whole.
fn low_dwords(v: [i64; 8], bits: u8) -> [i64; 8] {
    std::array::from_fn(|k| {
        if bits >> k & 1 == 1 {
            v[k] as i32 as i64
        } else {
            v[k]
        }
    })
}

/// The lanes moved into [2^low, 2^(low + 32)), `lzcnt_in`'s domain, both ends included
/// where a lane is an edge value.
fn window(a: &[i64; 8], low: u32) -> [i64; 8] {
    let width = (1u64 << (low + 32)) - (1 << low);
    a.map(|x| match x {
        0 => 1 << low,
        // In u64: at low = 31 the top end is 2^63 - 1, and 2^63 is not an i64.
        -1 => ((1u64 << (low + 32)) - 1) as i64,
        x => ((1u64 << low) + x as u64 % width) as i64,
    })
}

/// Two operands, shift counts and a mask's bits.
type Case = ([i64; 8], [i64; 8], [i64; 8], u8);

/// Lanes drawn from edge values and xorshift bits at every scale.
fn cases() -> Vec<Case> {
    let mut st = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        st ^= st << 13;
        st ^= st >> 7;
        st ^= st << 17;
        st
    };
    let edges = [
        0,
        1,
        -1,
        2,
        i32::MAX as i64,
        i32::MIN as i64,
        1 << 31,
        u32::MAX as i64,
        i64::MAX,
        i64::MIN,
        63,
        64,
        65,
        -64,
    ];
    let mut lane = |edge: bool| {
        let r = next();
        if edge {
            edges[(r % edges.len() as u64) as usize]
        } else {
            (r >> (r % 64)) as i64 * if r & 1 == 0 { 1 } else { -1 }
        }
    };
    (0..4000)
        .map(|k| {
            let a = std::array::from_fn(|_| lane(k % 3 == 0));
            let b = std::array::from_fn(|_| lane(k % 5 == 0));
            let c = std::array::from_fn(|_| lane(k % 7 == 0) & if k % 2 == 0 { 127 } else { -1 });
            (a, b, c, (k * 37 % 256) as u8)
        })
        .collect()
}

/// `run` (an implementation of W lanes) against `Portable<W>`.
fn compare<const W: usize>(
    name: &str,
    run: impl Fn(&[i64; 8], &[i64; 8], &[i64; 8], u8) -> Vec<[i64; 8]>,
) {
    for (a, b, c, bits) in cases() {
        let want = ops(Portable::<W>, &a, &b, &c, bits);
        let got = run(&a, &b, &c, bits);
        for (op, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(
                g, w,
                "{name}: operation {op} of {a:?} {b:?} {c:?} {bits:#x}"
            );
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_lanes_are_the_portable_ones() {
    use super::Avx2;
    #[target_feature(enable = "avx2")]
    fn run(s: Avx2, a: &[i64; 8], b: &[i64; 8], c: &[i64; 8], bits: u8) -> Vec<[i64; 8]> {
        ops(s, a, b, c, bits)
    }
    let Some(s) = Avx2::new() else {
        crate::skip::skipped("this CPU has no AVX2");
        return;
    };
    // SAFETY: the token says the CPU has AVX2.
    compare::<4>("avx2", |a, b, c, m| unsafe { run(s, a, b, c, m) });
    #[target_feature(enable = "avx2")]
    fn run2(s: Avx2, a: &[i64; 8], b: &[i64; 8], c: &[i64; 8], bits: u8) -> Vec<[i64; 8]> {
        ops(Twice(s), a, b, c, bits)
    }
    // SAFETY: as above.
    compare::<8>("twice avx2", |a, b, c, m| unsafe { run2(s, a, b, c, m) });
}

#[cfg(target_arch = "aarch64")]
#[test]
fn neon_lanes_are_the_portable_ones() {
    use super::Neon;
    let Some(s) = Neon::new() else {
        crate::skip::skipped("this CPU has no NEON");
        return;
    };
    compare::<4>("neon", |a, b, c, m| ops(s, a, b, c, m));
    compare::<8>("twice neon", |a, b, c, m| ops(Twice(s), a, b, c, m));
}

/// `Twice` on the definition: splitting lanes, masks, masked loads and the reductions
/// between two halves, against eight lanes defined directly.
#[test]
fn twice_is_eight_lanes() {
    compare::<8>("twice portable", |a, b, c, m| {
        ops(Twice(Portable::<4>), a, b, c, m)
    });
    compare::<4>("twice portable<2>", |a, b, c, m| {
        ops(Twice(Portable::<2>), a, b, c, m)
    });
}

/// The definition itself on a few hand-worked lanes.
#[test]
fn portable_definitions() {
    let s = Portable::<4>;
    let v = |x: i64| s.splat(x);
    assert_eq!(s.lzcnt(v(0))[0], 64);
    assert_eq!(s.lzcnt(v(1))[0], 63);
    assert_eq!(s.lzcnt(v(-1))[0], 0);
    assert_eq!(s.srl(v(-1), v(64))[0], 0);
    assert_eq!(s.sll(v(1), v(63))[0], i64::MIN);
    assert_eq!(s.mul_i32(v(0x1_ffff_ffff), v(3))[0], -3);
    assert_eq!(s.mul_u32(v(0x1_ffff_ffff), v(3))[0], 3 * u32::MAX as i64);
    assert_eq!(s.abs(v(i64::MIN))[0], i64::MIN);
    assert!(s.gt_u(v(-1), v(1)) == 0xf && s.gt(v(-1), v(1)) == 0);
    assert_eq!(s.splat_dwords(-2)[0], (-2i64 << 32) | 0xffff_fffe);
    assert_eq!(s.splat_dwords(7)[0], (7 << 32) + 7);
}
