//! One DOP853 step: the twelve stages, the (5,3) error estimate and the dense-output
//! coefficients, on a workspace allocated once per integration.
//!
//! With stages $k_s = f(t + c_s h, y + h \sum_j a_{sj} k_j)$ the new solution is
//! $y_{n+1} = y_n + h \sum_s b_s k_s$. Hairer's error measure combines a 5th-order estimate
//! $e_5 = \sum_s e_s k_s$ and a 3rd-order one $e_3 = \sum_s (b_s - \hat b_s) k_s$, weighted by
//! $sc_i = \mathrm{atol} + \mathrm{rtol} \max(|y_{n,i}|, |y_{n+1,i}|)$:
//!
//! $$ \mathrm{err} = |h| \frac{\sum_i (e_{5,i}/sc_i)^2}{\sqrt{N \left(\sum_i (e_{5,i}/sc_i)^2 +
//!    0.01 \sum_i (e_{3,i}/sc_i)^2\right)}}, $$
//!
//! a step being accepted when $\mathrm{err} \le 1$.
//!
//! The stage sums are element-wise kernels dispatched to the CPU's widest vector unit
//! ([`super::simd`]; the same bits as the baseline loops).
use super::simd::vectorised;
use super::tableau::{A, B, BHH, C, D, ER, STAGES};
use super::OdeSystem;

/// Scratch storage for one integration: all stages, one stage argument, the candidate
/// solution and the eight dense-output coefficient vectors.
pub(crate) struct Workspace {
    n: usize,
    /// Stage derivatives, stage `s` at `[s*n .. (s+1)*n]`.
    k: Vec<f64>,
    /// Argument of the stage being evaluated.
    y_stage: Vec<f64>,
    /// Candidate solution at `t + h`.
    pub(crate) y_new: Vec<f64>,
    /// Dense-output coefficients `r_0 .. r_7`, each of length `n`.
    pub(crate) cont: Vec<f64>,
    /// Scratch of the error estimate over one block of components: `Σ e_s k_s`, `Σ b_s k_s`,
    /// `Σ b̂_s k_s`.
    err: Vec<f64>,
}

impl Workspace {
    /// Allocates the workspace for a system of dimension `n`.
    pub(crate) fn new(n: usize) -> Self {
        Workspace {
            n,
            k: vec![0.0; STAGES * n],
            y_stage: vec![0.0; n],
            y_new: vec![0.0; n],
            cont: vec![0.0; 8 * n],
            err: vec![0.0; 3 * BLOCK],
        }
    }

    /// Stage 0, the derivative at the start of the step.
    pub(crate) fn k0_mut(&mut self) -> &mut [f64] {
        &mut self.k[..self.n]
    }

    /// Stage 0 as a slice.
    pub(crate) fn k0(&self) -> &[f64] {
        &self.k[..self.n]
    }

    /// Copies the FSAL stage 12 (derivative at the accepted point) into stage 0.
    pub(crate) fn shift_fsal(&mut self) {
        let n = self.n;
        self.k.copy_within(12 * n..13 * n, 0);
    }

    /// Evaluates stage `s` from the earlier stages: `k_s = f(t + c_s h, y + h sum a_sj k_j)`.
    fn stage<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, y: &[f64], s: usize) {
        let n = self.n;
        combine(&mut self.y_stage, y, h, &self.k, n, A[s]);
        let (_, rest) = self.k.split_at_mut(s * n);
        sys.rhs(t + C[s] * h, &self.y_stage, &mut rest[..n]);
    }

    /// Attempts a step of size `h` from `(t, y)` (stage 0 must hold `f(t, y)`): computes
    /// stages 1..=11, the candidate `y_new` and returns the scaled error `err` (accept if
    /// `err <= 1`; `NaN` or infinite values mean the step must be rejected).
    ///
    /// The stage sums of the error estimate are formed stage by stage over all components
    /// (contiguous, vectorised) in the order of the coefficient lists, so every component's
    /// sum is the same sequence of additions as a per-component loop: the same bits.
    pub(crate) fn attempt<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        y: &[f64],
        rtol: f64,
        atol: f64,
    ) -> f64 {
        for s in 1..12 {
            self.stage(sys, t, h, y, s);
        }
        let n = self.n;
        let (mut err5, mut err3) = (0.0, 0.0);
        for start in (0..n).step_by(BLOCK) {
            let end = (start + BLOCK).min(n);
            let len = end - start;
            let y_new = &mut self.y_new[start..end];
            combine_range(y_new, &y[start..end], h, &self.k, n, &B, start);
            let (e5, rest) = self.err.split_at_mut(BLOCK);
            let (b_sum, bhh_sum) = rest.split_at_mut(BLOCK);
            stage_sum(&mut e5[..len], &self.k, n, &ER, start);
            stage_sum(&mut b_sum[..len], &self.k, n, &B, start);
            stage_sum(&mut bhh_sum[..len], &self.k, n, &BHH, start);
            let sums = e5.iter().zip(b_sum.iter()).zip(bhh_sum.iter());
            for ((yi, yn), ((e, b), bh)) in y[start..end].iter().zip(&*y_new).zip(sums) {
                let sc = atol + rtol * yi.abs().max(yn.abs());
                err5 += (e / sc).powi(2);
                err3 += ((b - bh) / sc).powi(2);
            }
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * err5 * (1.0 / (n as f64 * deno)).sqrt()
    }

    /// Evaluates the FSAL stage 12, `f(t + h, y_new)`, after an accepted attempt.
    pub(crate) fn eval_fsal<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64) {
        let n = self.n;
        sys.rhs(t + h, &self.y_new, &mut self.k[12 * n..13 * n]);
    }

    /// Computes the dense-output coefficients of the accepted step `(t, y) -> (t+h, y_new)`
    /// (three more right-hand-side evaluations). Requires [`Self::eval_fsal`] first.
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn prepare_dense<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, y: &[f64]) {
        for s in 13..16 {
            self.stage(sys, t, h, y, s);
        }
        let n = self.n;
        let (r, k) = (&mut self.cont, &self.k);
        for i in 0..n {
            let ydiff = self.y_new[i] - y[i];
            let bspl = h * k[i] - ydiff;
            r[i] = y[i];
            r[n + i] = ydiff;
            r[2 * n + i] = bspl;
            r[3 * n + i] = ydiff - h * k[12 * n + i] - bspl;
            for (row, d) in D.iter().enumerate() {
                let sum: f64 = d.iter().map(|&(j, c)| c * k[j * n + i]).sum();
                r[(4 + row) * n + i] = h * sum;
            }
        }
    }
}

/// Components per block of the stage sums: a block's sums (4 KB each) stay in the L1 cache
/// while the stages are added. Every component sees the same additions in the same order as
/// without blocks (the error norm's sum over components too), so the results are the same bits.
const BLOCK: usize = 512;

vectorised! {
    /// `out = sum_j c_j k_j` over the listed stages for the components `start..start + out.len()`,
    /// added in the order listed (from `-0.0`, the start of `Iterator::sum` for `f64`).
    fn stage_sum / stage_sum_portable(
        out: &mut [f64],
        k: &[f64],
        n: usize,
        coeffs: &[(usize, f64)],
        start: usize,
    ) {
        out.fill(-0.0);
        let len = out.len();
        for &(j, c) in coeffs {
            let kj = &k[j * n + start..j * n + start + len];
            for (o, kj) in out.iter_mut().zip(kj) {
                *o += c * kj;
            }
        }
    }
}

/// `out = base + h * sum_j c_j k_j` over the listed stages, block by block ([`combine_range`]).
fn combine(out: &mut [f64], base: &[f64], h: f64, k: &[f64], n: usize, coeffs: &[(usize, f64)]) {
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        combine_range(
            &mut out[start..end],
            &base[start..end],
            h,
            k,
            n,
            coeffs,
            start,
        );
    }
}

vectorised! {
    /// [`combine`] for the components `start..start + out.len()` (`out`, `base`: those
    /// components), added in the order listed (the first stage's pass also copies `base`).
    fn combine_range / combine_range_portable(
        out: &mut [f64],
        base: &[f64],
        h: f64,
        k: &[f64],
        n: usize,
        coeffs: &[(usize, f64)],
        start: usize,
    ) {
        let len = out.len();
        let stage = |j: usize| &k[j * n + start..j * n + start + len];
        let Some((&(j0, c0), rest)) = coeffs.split_first() else {
            out.copy_from_slice(base);
            return;
        };
        let hc0 = h * c0;
        for ((o, b), kj) in out.iter_mut().zip(base).zip(stage(j0)) {
            *o = b + hc0 * kj;
        }
        for &(j, c) in rest {
            let hc = h * c;
            for (o, kj) in out.iter_mut().zip(stage(j)) {
                *o += hc * kj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// DOP853's stage sums through the dispatched kernels and their baseline versions: the same
    /// bits ([`super::super::simd`]), on stages spread over many binades.
    #[test]
    fn stage_kernels_give_the_baseline_bits() {
        let n = 3364;
        let v = |i: usize| {
            let s = ((i as u64 * 2654435761) % 1_000_003) as f64 / 1_000_003.0;
            (s - 0.5) * 10f64.powi((i % 19) as i32 - 9)
        };
        let k: Vec<f64> = (0..STAGES * n).map(v).collect();
        let y: Vec<f64> = (0..n).map(|i| v(i + 7)).collect();
        let (mut fast, mut plain) = (vec![0.0; BLOCK], vec![0.0; BLOCK]);
        for start in [0, BLOCK, n - BLOCK] {
            for coeffs in [A[11], &B[..], &ER[..]] {
                let base = &y[start..start + BLOCK];
                combine_range(&mut fast, base, 1.3e-3, &k, n, coeffs, start);
                combine_range_portable(&mut plain, base, 1.3e-3, &k, n, coeffs, start);
                assert!(fast
                    .iter()
                    .zip(&plain)
                    .all(|(f, p)| f.to_bits() == p.to_bits()));
                stage_sum(&mut fast, &k, n, coeffs, start);
                stage_sum_portable(&mut plain, &k, n, coeffs, start);
                assert!(fast
                    .iter()
                    .zip(&plain)
                    .all(|(f, p)| f.to_bits() == p.to_bits()));
            }
        }
    }
}
