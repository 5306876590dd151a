//! The bin systems of the ring (module [`super`]): `Z_n G_n = E_n` with the impedance
//! `Z_n = R_mesh + iω_n Λ(θ_n)`, one per DFT bin.
//!
//! For two and three meshes (the shipped cases) the solve is closed-form,
//! `G = adj(Z) E / det Z` (the cofactors of `Z`, no pivoting): `R_mesh = Cᵀ R_b C` is real
//! symmetric positive definite (positive branch resistances, a cycle basis `C` of full rank)
//! and `Λ(θ)` is Hermitian for real `θ` (`L⁽⁰⁾` symmetric), so for every `x`
//! `Re(xᴴ Z x) = xᴴ R_mesh x ≥ λ_min(R_mesh) |x|²`: every singular value of `Z` is at least
//! `λ_min(R_mesh)`, `‖Z⁻¹‖ ≤ 1 / λ_min(R_mesh)` and `|det Z| ≥ λ_min(R_mesh)^q > 0` at every
//! `ω`. The closed form is used where `|det Z|²` is a normal float (for physical impedances
//! always: `|det Z|² ≥ λ_min(R_mesh)^{2q}`); a bin outside that range (a singular impedance
//! among them), and every bin of more meshes, goes to Gaussian elimination with partial
//! pivoting ([`BinLu`]), whose singular impedance gives `NaN`s. The two agree to round-off
//! (tests).
//!
//! The closed form runs [`LANES`] bins at a time in structure-of-arrays lanes (each lane the
//! scalar complex arithmetic of one bin, in the same order), dispatched to the CPU's widest
//! vectors ([`crate::ode::simd`]: the same bits on every path).

use faer::{c64, Mat};
use num_complex::Complex64;
use std::ops::{Add, Mul, Neg, Sub};

/// Bins per step of the closed form (eight `f64`: one AVX-512 register).
pub(super) const LANES: usize = 8;

/// [`LANES`] complex numbers, real and imaginary parts apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Lanes {
    re: [f64; LANES],
    im: [f64; LANES],
}

impl Lanes {
    const ZERO: Lanes = Lanes {
        re: [0.0; LANES],
        im: [0.0; LANES],
    };
}

impl Add for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn add(mut self, o: Lanes) -> Lanes {
        for l in 0..LANES {
            self.re[l] += o.re[l];
            self.im[l] += o.im[l];
        }
        self
    }
}

impl Sub for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn sub(mut self, o: Lanes) -> Lanes {
        for l in 0..LANES {
            self.re[l] -= o.re[l];
            self.im[l] -= o.im[l];
        }
        self
    }
}

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(mut self) -> Lanes {
        for l in 0..LANES {
            self.re[l] = -self.re[l];
            self.im[l] = -self.im[l];
        }
        self
    }
}

impl Mul for Lanes {
    type Output = Lanes;
    /// The complex product lane by lane, in `num_complex`'s order (the same bits as `c64`'s).
    #[inline(always)]
    fn mul(self, o: Lanes) -> Lanes {
        let mut out = Lanes::ZERO;
        for l in 0..LANES {
            out.re[l] = self.re[l] * o.re[l] - self.im[l] * o.im[l];
            out.im[l] = self.re[l] * o.im[l] + self.im[l] * o.re[l];
        }
        out
    }
}

/// The adjugate and the determinant of a `2 × 2` matrix (of `c64` or [`Lanes`]).
#[inline(always)]
pub(super) fn adjugate2<T>(z: &[[T; 2]; 2]) -> ([[T; 2]; 2], T)
where
    T: Copy + Mul<Output = T> + Sub<Output = T> + Neg<Output = T>,
{
    let det = z[0][0] * z[1][1] - z[0][1] * z[1][0];
    ([[z[1][1], -z[0][1]], [-z[1][0], z[0][0]]], det)
}

/// The adjugate and the determinant of a `3 × 3` matrix (of `c64` or [`Lanes`]): the cofactors
/// by the cyclic rule `C_ij = z_{i+1,j+1} z_{i+2,j+2} − z_{i+1,j+2} z_{i+2,j+1}` (indices
/// mod 3), `det = Σ_j z_0j C_0j`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the cyclic indices
pub(super) fn adjugate3<T>(z: &[[T; 3]; 3]) -> ([[T; 3]; 3], T)
where
    T: Copy + Mul<Output = T> + Sub<Output = T> + Add<Output = T>,
{
    // Plain loops (closures in the kernels are not always inlined into their vector code).
    let mut adj = *z;
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            adj[j][i] = z[i1][j1] * z[i2][j2] - z[i1][j2] * z[i2][j1];
        }
    }
    let det = z[0][0] * adj[0][0] + z[0][1] * adj[1][0] + z[0][2] * adj[2][0];
    (adj, det)
}

/// The adjugate and the determinant of a square array of [`Lanes`] (a static call the kernels
/// inline: a function passed as a value was not inlined into their vector code).
pub(super) trait Adjugate: Sized {
    /// `(adj z, det z)`.
    fn adjugate(&self) -> (Self, Lanes);
}

impl Adjugate for [[Lanes; 2]; 2] {
    #[inline(always)]
    fn adjugate(&self) -> (Self, Lanes) {
        adjugate2(self)
    }
}

impl Adjugate for [[Lanes; 3]; 3] {
    #[inline(always)]
    fn adjugate(&self) -> (Self, Lanes) {
        adjugate3(self)
    }
}

/// `iΛ(θ_r)` of the ring's symbols as `q × q` arrays for every `r` of the `N` units:
/// `Λ(θ_{N−r}) = conj Λ(θ_r)`, so `symbols` (`r ≤ N/2`) serve all of them.
pub(super) fn i_symbols<const Q: usize>(symbols: &[Mat<c64>], units: usize) -> Vec<[[c64; Q]; Q]> {
    (0..units)
        .map(|r| {
            let (s, conjugate) = if r <= units / 2 {
                (&symbols[r], false)
            } else {
                (&symbols[units - r], true)
            };
            i_symbol(s, conjugate)
        })
        .collect()
}

/// `iΛ` (`i conj Λ` with `conjugate`) as a `q × q` array: `Z = R + ω iΛ` is then
/// `(R_ab − ω Im Λ_ab) + i ω Re Λ_ab`, [`BinLu`]'s impedance to the bit.
pub(super) fn i_symbol<const Q: usize>(s: &Mat<c64>, conjugate: bool) -> [[c64; Q]; Q] {
    std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            let v = s[(a, b)];
            let v = if conjugate { v.conj() } else { v };
            c64::new(-v.im, v.re)
        })
    })
}

/// The mesh resistance as a `q × q` array.
pub(super) fn resistance<const Q: usize>(r: &Mat<f64>) -> [[f64; Q]; Q] {
    std::array::from_fn(|a| std::array::from_fn(|b| r[(a, b)]))
}

/// The bins `n0..n0 + syms.len()` of the mesh spectra `bufs` (`E` in, `G` out;
/// `bufs[c Q + a]`: right-hand side `c`, mesh `a`) of a ring of `ns` samples at spacing `dt`
/// by the closed form `G = adj(Z) E / det Z` (module docs), `syms[i]` the bin `n0 + i`'s
/// `iΛ`, [`LANES`] bins at a time; the bins out of the closed form's range are left as they
/// are and pushed on `failed`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane loops: the vector code
fn closed_range<const Q: usize>(
    res: &[[f64; Q]; Q],
    syms: &[[[c64; Q]; Q]],
    (n0, ns, dt): (usize, usize, f64),
    bufs: &mut [Vec<Complex64>],
    failed: &mut Vec<usize>,
) where
    [[Lanes; Q]; Q]: Adjugate,
{
    let packs = bufs.len() / Q;
    for (k, chunk) in syms.chunks(LANES).enumerate() {
        let start = n0 + k * LANES;
        let len = chunk.len();
        let mut w = [0.0; LANES];
        for (l, w) in w.iter_mut().enumerate().take(len) {
            // `bin_omega`'s arithmetic, inline (the same bits).
            let n = start + l;
            let signed = if n <= ns / 2 {
                n as f64
            } else {
                n as f64 - ns as f64
            };
            *w = 2.0 * std::f64::consts::PI * signed / (ns as f64 * dt);
        }
        // Lanes past the range: Z = R (positive definite), E = 0, not stored.
        let mut z = [[Lanes::ZERO; Q]; Q];
        for a in 0..Q {
            for b in 0..Q {
                z[a][b].re = [res[a][b]; LANES];
                for (l, s) in chunk.iter().enumerate() {
                    z[a][b].re[l] = res[a][b] + w[l] * s[a][b].re;
                    z[a][b].im[l] = w[l] * s[a][b].im;
                }
            }
        }
        let (adj, det) = z.adjugate();
        let mut inv = Lanes::ZERO;
        let mut ok = [false; LANES];
        for l in 0..LANES {
            let n2 = det.re[l] * det.re[l] + det.im[l] * det.im[l];
            ok[l] = (f64::MIN_POSITIVE..=f64::MAX).contains(&n2);
            let r = 1.0 / n2;
            inv.re[l] = det.re[l] * r;
            inv.im[l] = -det.im[l] * r;
        }
        for c in 0..packs {
            let mut e = [Lanes::ZERO; Q];
            for (b, e) in e.iter_mut().enumerate() {
                for (l, v) in bufs[c * Q + b][start..start + len].iter().enumerate() {
                    e.re[l] = v.re;
                    e.im[l] = v.im;
                }
            }
            for (a, row) in adj.iter().enumerate() {
                let mut g = row[0] * e[0];
                for b in 1..Q {
                    g = g + row[b] * e[b];
                }
                let g = g * inv;
                let out = &mut bufs[c * Q + a][start..start + len];
                for (l, v) in out.iter_mut().enumerate() {
                    if ok[l] {
                        *v = c64::new(g.re[l], g.im[l]);
                    }
                }
            }
        }
        for (l, ok) in ok.iter().enumerate().take(len) {
            if !ok {
                failed.push(start + l);
            }
        }
    }
}

crate::ode::simd::vectorised! {
    /// [`closed_range`] for two meshes (dispatched to the CPU's widest vectors).
    pub(super) fn closed_range2 / closed_range2_portable(
        res: &[[f64; 2]; 2],
        syms: &[[[c64; 2]; 2]],
        bins: (usize, usize, f64),
        bufs: &mut [Vec<Complex64>],
        failed: &mut Vec<usize>,
    ) {
        closed_range(res, syms, bins, bufs, failed);
    }
}

crate::ode::simd::vectorised! {
    /// [`closed_range`] for three meshes (dispatched to the CPU's widest vectors).
    pub(super) fn closed_range3 / closed_range3_portable(
        res: &[[f64; 3]; 3],
        syms: &[[[c64; 3]; 3]],
        bins: (usize, usize, f64),
        bufs: &mut [Vec<Complex64>],
        failed: &mut Vec<usize>,
    ) {
        closed_range(res, syms, bins, bufs, failed);
    }
}

/// The currents `G = (R_mesh + iω Λ)⁻¹ E` of the ring bins by Gaussian elimination with
/// partial pivoting, in place, with the impedance and right-hand sides kept from bin to bin.
/// The systems are `n_mesh × n_mesh`: a general LU with its scratch stack (faer's, used
/// before) spent more in its setup than in the arithmetic, a fifth of a network heave point.
pub(super) struct BinLu {
    q: usize,
    r: usize,
    /// The impedance, row-major `q × q`, then its elimination.
    z: Vec<c64>,
    /// `E`, row-major `q × r`, then `G`.
    rhs: Vec<c64>,
}

impl BinLu {
    /// For `q` meshes and `r` right-hand sides.
    pub(super) fn new(q: usize, r: usize) -> BinLu {
        BinLu {
            q,
            r,
            z: vec![c64::new(0.0, 0.0); q * q],
            rhs: vec![c64::new(0.0, 0.0); q * r],
        }
    }

    /// Bin `n` of the mesh spectra `bufs` (`E` in, `G` out; `bufs[c q + a]`: right-hand side
    /// `c`, mesh `a`) at `ω` with the symbol `Λ` (its conjugate with `conjugate`); `NaN`s when
    /// the impedance is singular.
    pub(super) fn solve(
        &mut self,
        resistance: &Mat<f64>,
        (symbol, conjugate): (&Mat<c64>, bool),
        omega: f64,
        bufs: &mut [Vec<Complex64>],
        n: usize,
    ) {
        let (q, r) = (self.q, self.r);
        for a in 0..q {
            for b in 0..q {
                let s = symbol[(a, b)];
                let s = if conjugate { s.conj() } else { s };
                self.z[a * q + b] = c64::new(resistance[(a, b)], 0.0) + s * c64::new(0.0, omega);
            }
            for c in 0..r {
                self.rhs[a * r + c] = bufs[c * q + a][n];
            }
        }
        self.eliminate();
        let finite = self
            .rhs
            .iter()
            .all(|v| v.re.is_finite() && v.im.is_finite());
        for (i, b) in bufs.iter_mut().enumerate() {
            b[n] = if finite {
                self.rhs[(i % q) * r + i / q]
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
        }
    }

    /// `rhs ← z⁻¹ rhs`: forward elimination with the row of the largest pivot (compared by
    /// `|z|²`, the same choice without a square root), then back substitution (a zero pivot
    /// gives non-finite values, reported by [`BinLu::solve`]).
    fn eliminate(&mut self) {
        let (q, r) = (self.q, self.r);
        let (z, rhs) = (&mut self.z, &mut self.rhs);
        for k in 0..q {
            let p = (k..q)
                .max_by(|&a, &b| z[a * q + k].norm_sqr().total_cmp(&z[b * q + k].norm_sqr()))
                .unwrap_or(k);
            if p != k {
                for j in 0..q {
                    z.swap(k * q + j, p * q + j);
                }
                for c in 0..r {
                    rhs.swap(k * r + c, p * r + c);
                }
            }
            let inv = c64::new(1.0, 0.0) / z[k * q + k];
            for i in k + 1..q {
                let f = z[i * q + k] * inv;
                for j in k + 1..q {
                    let v = z[k * q + j];
                    z[i * q + j] -= f * v;
                }
                for c in 0..r {
                    let v = rhs[k * r + c];
                    rhs[i * r + c] -= f * v;
                }
            }
        }
        for k in (0..q).rev() {
            let inv = c64::new(1.0, 0.0) / z[k * q + k];
            for c in 0..r {
                let mut v = rhs[k * r + c];
                for j in k + 1..q {
                    v -= z[k * q + j] * rhs[j * r + c];
                }
                rhs[k * r + c] = v * inv;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic sequence in `[-1, 1)`.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// `n` random well-posed systems of `Q` meshes, two right-hand sides: `R = AAᵀ + 0.01 I`
    /// (positive definite), `Λ = B + Bᴴ` (Hermitian), `ω` over six decades (the reactance from
    /// far below to far above the resistance); the closed form (dispatched kernel) against
    /// the elimination, each entry of `G` within `1e-15 κ` of `|G|` (both solves' round-off,
    /// `κ = ‖Z‖_F / λ_min(R) ≥ ‖Z‖ ‖Z⁻¹‖`; measured 9e-17 κ, up to 3e-14 of `|G|`). The
    /// dispatched kernel gives the baseline's bits. Returns the largest error over `κ`.
    fn random_systems<const Q: usize>(
        kernel: ClosedRange<Q>,
        portable: ClosedRange<Q>,
        n: usize,
    ) -> f64 {
        let mut rng = Lcg(Q as u64 * 977);
        let mut worst = 0.0_f64;
        for _ in 0..n {
            let a = Mat::from_fn(Q, Q, |_, _| rng.next());
            let r = Mat::from_fn(Q, Q, |i, j| {
                (0..Q).map(|k| a[(i, k)] * a[(j, k)]).sum::<f64>() + if i == j { 0.01 } else { 0.0 }
            });
            let b = Mat::from_fn(Q, Q, |_, _| c64::new(rng.next(), rng.next()));
            let lambda = Mat::from_fn(Q, Q, |i, j| b[(i, j)] + b[(j, i)].conj());
            // Bins 0..11 of a ring of 24 samples (dt = 1): ω_n = 2πn/24, scaled by 10^k.
            let scale = 10f64.powf(3.0 * rng.next() - 1.0);
            let ns = 24;
            let len = 11;
            let syms: Vec<[[c64; Q]; Q]> = (0..len)
                .map(|_| {
                    let s = Mat::from_fn(Q, Q, |i, j| lambda[(i, j)] * scale);
                    i_symbol::<Q>(&s, false)
                })
                .collect();
            let e: Vec<Vec<Complex64>> = (0..2 * Q)
                .map(|_| (0..len).map(|_| c64::new(rng.next(), rng.next())).collect())
                .collect();
            let (mut fast, mut plain, mut reference) = (e.clone(), e.clone(), e);
            let mut failed = Vec::new();
            kernel(&resistance(&r), &syms, (0, ns, 1.0), &mut fast, &mut failed);
            portable(
                &resistance(&r),
                &syms,
                (0, ns, 1.0),
                &mut plain,
                &mut failed,
            );
            assert!(failed.is_empty());
            assert_eq!(fast, plain, "dispatched and baseline bits");
            let mut lu = BinLu::new(Q, 2);
            let s = Mat::from_fn(Q, Q, |i, j| lambda[(i, j)] * scale);
            for k in 0..len {
                let omega = 2.0 * std::f64::consts::PI * k as f64 / ns as f64;
                lu.solve(&r, (&s, false), omega, &mut reference, k);
                // ‖Z‖ ‖Z⁻¹‖ ≤ ‖Z‖_F / λ_min(R), λ_min(R) ≥ 0.01 (module docs).
                let z_norm = (0..Q * Q)
                    .map(|i| {
                        let (a, b) = (i / Q, i % Q);
                        (c64::new(r[(a, b)], 0.0) + s[(a, b)] * c64::new(0.0, omega)).norm_sqr()
                    })
                    .sum::<f64>()
                    .sqrt();
                let kappa = z_norm / 0.01;
                for c in 0..2 {
                    let size = (0..Q)
                        .map(|i| reference[c * Q + i][k].norm_sqr())
                        .sum::<f64>()
                        .sqrt();
                    for i in 0..Q {
                        let d = (fast[c * Q + i][k] - reference[c * Q + i][k]).norm() / size;
                        worst = worst.max(d / kappa);
                        assert!(d < 1e-15 * kappa, "{Q} meshes, bin {k}: {d:e}, κ {kappa:e}");
                    }
                }
            }
        }
        worst
    }

    use super::super::ClosedRange;

    #[test]
    fn closed_form_solves_random_well_posed_systems() {
        let two = random_systems::<2>(closed_range2, closed_range2_portable, 300);
        let three = random_systems::<3>(closed_range3, closed_range3_portable, 300);
        eprintln!("closed form vs elimination, random systems: 2 x 2 {two:e}, 3 x 3 {three:e}");
    }

    /// A singular impedance is left to the elimination: the kernel leaves the bin as it was
    /// and reports it; the other bins of its lanes are solved.
    #[test]
    fn closed_form_reports_a_singular_impedance() {
        let ones = [[1.0; 3]; 3];
        let mut syms = vec![[[c64::new(0.0, 0.0); 3]; 3]; 3];
        // Bin 0 (ω = 0): Z = the rank-one matrix of ones; bins 1 and 2: Z = ones + iω I.
        for s in syms.iter_mut().skip(1) {
            for (a, row) in s.iter_mut().enumerate() {
                row[a] = c64::new(0.0, 1.0);
            }
        }
        let e: Vec<Vec<Complex64>> = (0..3)
            .map(|i| vec![c64::new(i as f64 + 1.0, 0.5); 3])
            .collect();
        let mut bufs = e.clone();
        let mut failed = Vec::new();
        closed_range3(&ones, &syms, (0, 8, 1.0), &mut bufs, &mut failed);
        assert_eq!(failed, vec![0]);
        assert!((0..3).all(|a| bufs[a][0] == e[a][0]));
        assert!((0..3).all(|a| bufs[a][1] != e[a][1] && bufs[a][1].re.is_finite()));
    }

    /// The elimination solves `Z G = E` for two right-hand sides to round-off (residual below
    /// 1e-13 of `|Z| |G|`), with a zero leading entry that needs the row exchange, and reports a
    /// singular impedance as `NaN`s.
    #[test]
    fn bin_elimination_solves_and_pivots() {
        let r = Mat::from_fn(3, 3, |a, b| if a == b { 0.0 } else { 0.1 * (a + b) as f64 });
        // Z[0][0] = 0: the first column's pivot is in another row.
        let symbol = Mat::from_fn(3, 3, |a, b| match (a, b) {
            (0, 0) => c64::new(0.0, 0.0),
            _ => c64::new(1.0 + (a * 3 + b) as f64, 0.5 * a as f64),
        });
        let omega = 0.7;
        let e: Vec<Vec<Complex64>> = (0..6)
            .map(|i| vec![c64::new(i as f64 - 2.0, 1.0)])
            .collect();
        let mut bufs = e.clone();
        let mut lu = BinLu::new(3, 2);
        lu.solve(&r, (&symbol, false), omega, &mut bufs, 0);
        let z =
            |a: usize, b: usize| c64::new(r[(a, b)], 0.0) + symbol[(a, b)] * c64::new(0.0, omega);
        let z_max = (0..9).map(|i| z(i / 3, i % 3).norm()).fold(0.0, f64::max);
        let g_max = bufs.iter().map(|b| b[0].norm()).fold(0.0, f64::max);
        for c in 0..2 {
            for a in 0..3 {
                let lhs: c64 = (0..3).map(|b| z(a, b) * bufs[c * 3 + b][0]).sum();
                assert!(
                    (lhs - e[c * 3 + a][0]).norm() < 1e-13 * z_max * g_max,
                    "{lhs} {}",
                    e[c * 3 + a][0]
                );
            }
        }
        let singular = Mat::from_fn(3, 3, |_, _| 1.0);
        let zero = Mat::from_fn(3, 3, |_, _| c64::new(0.0, 0.0));
        let mut bufs = e.clone();
        lu.solve(&singular, (&zero, false), 0.0, &mut bufs, 0);
        assert!(bufs.iter().all(|b| b[0].re.is_nan()));
    }
}
