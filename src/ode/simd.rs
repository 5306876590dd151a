//! Run-time dispatch of element-wise kernels to the widest vector unit of the CPU.
//!
//! The crate is built for the baseline `x86_64` target (SSE2: two `f64` per instruction). A
//! kernel declared with [`vectorised!`] is compiled three times, for AVX-512F (eight lanes),
//! AVX2 (four) and the baseline, and the fastest the CPU supports is called
//! (`is_x86_feature_detected!` caches its answer: one load per call). The kernels are
//! element-wise sums of products written as plain loops; Rust never contracts `a * b + c` into
//! a fused multiply-add, so every lane performs the same roundings as the scalar loop and the
//! three versions give **the same bits** (tests below). On the 58 x 58 monodromy this took
//! DOP853's stage arithmetic from ~43 % to ~8 % of a heave Floquet point (benches/README.md,
//! session 12).

/// Declares `fn $name(args)` (no return value) and its baseline version `fn $portable(args)`:
/// `$name` runs the body compiled for AVX-512F or AVX2 when the CPU has them, else the
/// baseline. Arguments are plain identifiers with their types.
macro_rules! vectorised {
    ($(#[$m:meta])* $vis:vis fn $name:ident / $portable:ident ($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$m])*
        #[inline(always)]
        $vis fn $portable($($arg: $ty),*) $body

        $(#[$m])*
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) {
                    $portable($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) {
                    $portable($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports AVX-512F (checked on the line above).
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked on the line above).
                    return unsafe { avx2($($arg),*) };
                }
            }
            $portable($($arg),*)
        }
    };
}
pub(crate) use vectorised;

#[cfg(test)]
mod tests {
    vectorised! {
        /// `out = base + h Σ_j c_j x_j` over three vectors (a DOP853 stage argument).
        fn axpy3 / axpy3_portable(out: &mut [f64], base: &[f64], h: f64, x: &[[f64; 3]]) {
            for (i, o) in out.iter_mut().enumerate() {
                *o = base[i];
            }
            for (j, c) in [0.3, -1.7, 2.9].into_iter().enumerate() {
                let hc = h * c;
                for (o, xi) in out.iter_mut().zip(x) {
                    *o += hc * xi[j];
                }
            }
        }
    }

    /// The dispatched kernel and its baseline version agree bit for bit on values spread over
    /// many binades (where a fused multiply-add or a reordered sum would differ).
    #[test]
    fn dispatch_gives_the_baseline_bits() {
        let n = 1001;
        let v = |i: usize, k: u64| {
            let s = ((i as u64 * 2654435761 + k * 40503) % 1_000_003) as f64 / 1_000_003.0;
            (s - 0.5) * 10f64.powi((i % 23) as i32 - 11)
        };
        let base: Vec<f64> = (0..n).map(|i| v(i, 1)).collect();
        let x: Vec<[f64; 3]> = (0..n).map(|i| [v(i, 2), v(i, 3), v(i, 4)]).collect();
        let (mut fast, mut plain) = (vec![0.0; n], vec![0.0; n]);
        axpy3(&mut fast, &base, 0.37, &x);
        axpy3_portable(&mut plain, &base, 0.37, &x);
        for (f, p) in fast.iter().zip(&plain) {
            assert_eq!(f.to_bits(), p.to_bits());
        }
    }
}
