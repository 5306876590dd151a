//! Blocked complex dot products of the Hill matrix's sums (most of a two-row Hill point):
//! `out[q] = (Re, Im) Σ_j u_j x_{q,j}` for up to three columns `x_q` per pass over `u`, real and
//! imaginary parts stored apart. Four accumulators per part (element `j` into lane `j mod 4`,
//! the tail into lane 0, the lanes summed in order at the end), on AVX2 one 256-bit register
//! each, with the same operations lane by lane and no fused multiply-adds: every CPU and every
//! blocking give the portable single dot product's bits (tested).

/// `out[b] = (Re, Im) Σ u x_b` for the columns `x(b)`, `b < out.len()`, in blocks of up to
/// three columns per pass over `u` ([`dot3_into`], [`dot2_into`], [`dot_into`]).
pub(super) fn dots<'x>(
    u: (&[f64], &[f64]),
    x: impl Fn(usize) -> (&'x [f64], &'x [f64]),
    out: &mut [[f64; 2]],
) {
    let mut b = 0;
    while b < out.len() {
        match out.len() - b {
            1 => {
                let (xr, xi) = x(b);
                dot_into(u.0, u.1, xr, xi, &mut out[b]);
                b += 1;
            }
            2 => {
                let block: &mut [[f64; 2]; 2] = (&mut out[b..b + 2]).try_into().expect("two");
                dot2_into(u.0, u.1, [x(b), x(b + 1)], block);
                b += 2;
            }
            _ => {
                let block: &mut [[f64; 2]; 3] = (&mut out[b..b + 3]).try_into().expect("three");
                dot3_into(u.0, u.1, [x(b), x(b + 1), x(b + 2)], block);
                b += 3;
            }
        }
    }
}

/// `out[q] = (Re, Im) Σ u x_q` for `N` columns `x_q` in one pass: per part four accumulators,
/// element `c` into lane `c mod 4` (the tail into lane 0), summed in lane order at the end.
/// Dispatched to AVX2 (also on AVX-512 CPUs: four lanes are one 256-bit register) with the
/// same operations lane by lane (no fused multiply-adds), so every CPU gives the baseline's
/// bits (`tests::blocked_dots_give_the_single_dot_bits`); the compiler's own vectorisation of
/// the baseline paired each product's real and imaginary parts in one 128-bit register.
fn dots_n<const N: usize>(
    ur: &[f64],
    ui: &[f64],
    x: [(&[f64], &[f64]); N],
    out: &mut [[f64; 2]; N],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked on the line above).
            return unsafe { dots_avx2(ur, ui, x, out) };
        }
    }
    dots_portable(ur, ui, x, out)
}

/// The baseline of [`dots_n`].
fn dots_portable<const N: usize>(
    ur: &[f64],
    ui: &[f64],
    x: [(&[f64], &[f64]); N],
    out: &mut [[f64; 2]; N],
) {
    const W: usize = 4;
    let n = ur.len();
    let ui = &ui[..n];
    let x: [(&[f64], &[f64]); N] = x.map(|(r, i)| (&r[..n], &i[..n]));
    let (mut sr, mut si) = ([[0.0; W]; N], [[0.0; W]; N]);
    let m = n - n % W;
    for c in (0..m).step_by(W) {
        for l in 0..W {
            let (a, b) = (ur[c + l], ui[c + l]);
            for q in 0..N {
                let (xr, xi) = x[q];
                sr[q][l] += a * xr[c + l] - b * xi[c + l];
                si[q][l] += a * xi[c + l] + b * xr[c + l];
            }
        }
    }
    finish(ur, ui, &x, m, (&mut sr, &mut si), out);
}

/// The tail `m..n` of [`dots_n`] into lane 0, then each part's lanes summed in order.
fn finish<const N: usize>(
    ur: &[f64],
    ui: &[f64],
    x: &[(&[f64], &[f64]); N],
    m: usize,
    (sr, si): (&mut [[f64; 4]; N], &mut [[f64; 4]; N]),
    out: &mut [[f64; 2]; N],
) {
    for c in m..ur.len() {
        let (a, b) = (ur[c], ui[c]);
        for q in 0..N {
            let (xr, xi) = x[q];
            sr[q][0] += a * xr[c] - b * xi[c];
            si[q][0] += a * xi[c] + b * xr[c];
        }
    }
    let s = |v: [f64; 4]| v.iter().sum::<f64>();
    for q in 0..N {
        out[q] = [s(sr[q]), s(si[q])];
    }
}

/// [`dots_portable`] with the four lanes in one AVX2 register per accumulator.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn dots_avx2<const N: usize>(
    ur: &[f64],
    ui: &[f64],
    x: [(&[f64], &[f64]); N],
    out: &mut [[f64; 2]; N],
) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
        _mm256_sub_pd,
    };
    const W: usize = 4;
    let n = ur.len();
    // Every slice at least n long: the loads below stay in bounds.
    let ui = &ui[..n];
    let x: [(&[f64], &[f64]); N] = x.map(|(r, i)| (&r[..n], &i[..n]));
    let m = n - n % W;
    let mut sr = [_mm256_setzero_pd(); N];
    let mut si = [_mm256_setzero_pd(); N];
    let mut c = 0;
    while c < m {
        // SAFETY: c + W <= m <= n, the length of every slice.
        let (a, b) = unsafe {
            (
                _mm256_loadu_pd(ur.as_ptr().add(c)),
                _mm256_loadu_pd(ui.as_ptr().add(c)),
            )
        };
        for q in 0..N {
            // SAFETY: as above.
            let (xr, xi) = unsafe {
                (
                    _mm256_loadu_pd(x[q].0.as_ptr().add(c)),
                    _mm256_loadu_pd(x[q].1.as_ptr().add(c)),
                )
            };
            let re = _mm256_sub_pd(_mm256_mul_pd(a, xr), _mm256_mul_pd(b, xi));
            let im = _mm256_add_pd(_mm256_mul_pd(a, xi), _mm256_mul_pd(b, xr));
            sr[q] = _mm256_add_pd(sr[q], re);
            si[q] = _mm256_add_pd(si[q], im);
        }
        c += W;
    }
    let (mut lr, mut li) = ([[0.0; W]; N], [[0.0; W]; N]);
    for q in 0..N {
        // SAFETY: each destination holds four f64.
        unsafe {
            _mm256_storeu_pd(lr[q].as_mut_ptr(), sr[q]);
            _mm256_storeu_pd(li[q].as_mut_ptr(), si[q]);
        }
    }
    finish(ur, ui, &x, m, (&mut lr, &mut li), out);
}

/// `out = (Re, Im) Σ u x` ([`dots_n`] of one column): the Hill matrix's sums are most of a
/// two-row Hill point.
fn dot_into(ur: &[f64], ui: &[f64], xr: &[f64], xi: &[f64], out: &mut [f64; 2]) {
    let mut one = [[0.0; 2]];
    dots_n(ur, ui, [(xr, xi)], &mut one);
    *out = one[0];
}

/// The baseline of [`dot_into`].
#[cfg(test)]
fn dot_portable(ur: &[f64], ui: &[f64], xr: &[f64], xi: &[f64], out: &mut [f64; 2]) {
    let mut one = [[0.0; 2]];
    dots_portable(ur, ui, [(xr, xi)], &mut one);
    *out = one[0];
}

/// [`dots_n`] of two columns.
fn dot2_into(ur: &[f64], ui: &[f64], x: [(&[f64], &[f64]); 2], out: &mut [[f64; 2]; 2]) {
    dots_n(ur, ui, x, out);
}

/// [`dots_n`] of three columns.
fn dot3_into(ur: &[f64], ui: &[f64], x: [(&[f64], &[f64]); 3], out: &mut [[f64; 2]; 3]) {
    dots_n(ur, ui, x, out);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dispatched dot product and its baseline version agree bit for bit on values spread
    /// over many binades (where a fused multiply-add or a reordered sum would differ), with a
    /// tail that is not a whole number of accumulators.
    /// Entry `i` of test vector `k`: a fixed pseudo-random value in `[-0.5, 0.5)` times a
    /// power of ten cycling over `binades` binades centred on 1.
    fn spread(i: usize, k: u64, binades: usize) -> f64 {
        let s = ((i as u64 * 2654435761 + k * 40503) % 1_000_003) as f64 / 1_000_003.0;
        (s - 0.5) * 10f64.powi((i % binades) as i32 - (binades / 2) as i32)
    }

    #[test]
    fn dispatched_dot_gives_the_baseline_bits() {
        let v = |i: usize, k: u64| spread(i, k, 23);
        for n in [0, 3, 257, 1001] {
            let [ur, ui, xr, xi]: [Vec<f64>; 4] =
                std::array::from_fn(|k| (0..n).map(|i| v(i, k as u64 + 1)).collect());
            let (mut fast, mut plain) = ([0.0; 2], [0.0; 2]);
            dot_into(&ur, &ui, &xr, &xi, &mut fast);
            dot_portable(&ur, &ui, &xr, &xi, &mut plain);
            assert_eq!(fast.map(f64::to_bits), plain.map(f64::to_bits), "n = {n}");
        }
    }

    /// The blocked dot products (one to five columns per `u`, in blocks of three, two and
    /// one) give each column's [`dot_portable`] bits.
    #[test]
    fn blocked_dots_give_the_single_dot_bits() {
        let v = |i: usize, k: u64| spread(i, k, 19);
        for n in [0, 5, 258, 1001] {
            let col = |k: u64| -> Vec<f64> { (0..n).map(|i| v(i, k)).collect() };
            let (ur, ui) = (col(1), col(2));
            let xs: Vec<(Vec<f64>, Vec<f64>)> =
                (0..5).map(|q| (col(10 + q), col(20 + q))).collect();
            for cols in 1..=5 {
                let mut got = vec![[0.0; 2]; cols];
                dots((&ur, &ui), |b| (&xs[b].0[..], &xs[b].1[..]), &mut got);
                for (b, g) in got.iter().enumerate() {
                    let mut want = [0.0; 2];
                    dot_portable(&ur, &ui, &xs[b].0, &xs[b].1, &mut want);
                    assert_eq!(
                        g.map(f64::to_bits),
                        want.map(f64::to_bits),
                        "n {n}, {cols} columns"
                    );
                }
            }
        }
    }
}
