//! The assembly of a unit's matrices (module [`super`], its equations): the winding matrix
//! `W` (loops × branches, `W[k, b] = s_k`), the cycle basis `C` (given and checked, or the
//! spanning forest's), the loop blocks `M⁽ᵐ⁾` of unit 0 with unit `m` (kept while
//! `max |M⁽ᵐ⁾| ≥ tol · max_k L_k`), and the branch matrices `R_b = diag(Σ R_k + R_c)`,
//! `L_b⁽ᵐ⁾ = Wᵀ M⁽ᵐ⁾ W (+ diag L_c for m = 0)`.

use super::spec::{UnitError, UnitLoop, UnitOptions, UnitSpec};
use crate::network::close::section_averaged_mutual;
use crate::network::topology::Topology;
use faer::Mat;

/// Safety cap on the number of neighbour units coupled (as the guideway's).
const MAX_NEIGHBOURS: usize = 400;

/// The winding matrix `W` (loops × branches): `W[k, b] = s_k` for loop `k` in branch `b`;
/// errors for a missing loop, a sign other than ±1 and a loop named twice.
pub(super) fn winding_matrix(spec: &UnitSpec) -> Result<Mat<f64>, UnitError> {
    let n_loops = spec.loops.len();
    let mut winding = Mat::zeros(n_loops, spec.branches.len());
    let mut owner: Vec<Option<usize>> = vec![None; n_loops];
    for (b, branch) in spec.branches.iter().enumerate() {
        for &(k, sign) in &branch.loops {
            if k >= n_loops {
                return Err(UnitError::MissingLoop {
                    branch: b,
                    loop_index: k,
                    loops: n_loops,
                });
            }
            if sign != 1.0 && sign != -1.0 {
                return Err(UnitError::BadSign {
                    branch: b,
                    loop_index: k,
                    sign,
                });
            }
            if let Some(first) = owner[k] {
                return Err(UnitError::LoopReused {
                    loop_index: k,
                    first,
                    second: b,
                });
            }
            owner[k] = Some(b);
            winding[(k, b)] = sign;
        }
    }
    Ok(winding)
}

/// The cycle basis `C`: the given one, checked, or the fundamental basis.
pub(super) fn cycle_basis(spec: &UnitSpec, topology: &Topology) -> Result<Mat<f64>, UnitError> {
    Ok(match &spec.meshes {
        Some(c) => {
            topology.check_basis(c)?;
            c.clone()
        }
        None => topology.fundamental_basis()?,
    })
}

/// The loop blocks `M⁽ᵐ⁾`, `m = 0, 1, ...` while `max |M⁽ᵐ⁾| ≥ tol · max L_k` (only `m = 0`
/// without coupling).
pub(super) fn loop_matrices(
    spec: &UnitSpec,
    opts: &UnitOptions,
) -> Result<Vec<Mat<f64>>, UnitError> {
    let selfs: Vec<f64> = spec.loops.iter().map(UnitLoop::self_inductance).collect();
    let largest = selfs.iter().copied().fold(0.0, f64::max);
    let mut blocks = vec![loop_block(spec, 0, &selfs, opts)?];
    if opts.coupling {
        for m in 1..=MAX_NEIGHBOURS {
            let block = loop_block(spec, m, &selfs, opts)?;
            if block.norm_max() < opts.tolerance * largest {
                break;
            }
            blocks.push(block);
        }
    }
    Ok(blocks)
}

/// `R_b = diag(Σ_{k∈b} R_k + R_c)` and `L_b⁽ᵐ⁾ = Wᵀ M⁽ᵐ⁾ W (+ diag L_c for m = 0)`.
pub(super) fn branch_matrices(
    spec: &UnitSpec,
    winding: &Mat<f64>,
    loop_resistance: &[f64],
    loop_inductance: &[Mat<f64>],
) -> (Mat<f64>, Vec<Mat<f64>>) {
    let nb = spec.branches.len();
    let resistance = Mat::from_fn(nb, nb, |a, b| {
        if a != b {
            return 0.0;
        }
        let branch = &spec.branches[b];
        branch
            .loops
            .iter()
            .map(|&(k, _)| loop_resistance[k])
            .sum::<f64>()
            + branch.cable_resistance
    });
    let inductance = loop_inductance
        .iter()
        .enumerate()
        .map(|(m, block)| {
            let mut lb = winding.transpose() * block * winding;
            if m == 0 {
                for (b, branch) in spec.branches.iter().enumerate() {
                    lb[(b, b)] += branch.cable_inductance;
                }
            }
            lb
        })
        .collect();
    (resistance, inductance)
}

/// `M⁽ᵐ⁾`: loop `k` of unit 0 with loop `k'` of unit `m` (self inductances on the diagonal of
/// `m = 0`); [`UnitError::LoopsTouch`] for a non-finite entry.
fn loop_block(
    spec: &UnitSpec,
    m: usize,
    selfs: &[f64],
    opts: &UnitOptions,
) -> Result<Mat<f64>, UnitError> {
    let n = spec.loops.len();
    let shift = m as f64 * spec.pitch;
    let mut out = Mat::zeros(n, n);
    for a in 0..n {
        for b in 0..n {
            if m == 0 && b < a {
                out[(a, b)] = out[(b, a)];
                continue;
            }
            let value = if m == 0 && a == b {
                selfs[a]
            } else {
                let (la, lb) = (&spec.loops[a], &spec.loops[b]);
                let target = lb.shape.shifted_x(shift);
                match &opts.close {
                    None => la.shape.mutual(&target),
                    Some(close) => section_averaged_mutual(
                        &la.shape,
                        la.conductor.area.sqrt(),
                        &target,
                        lb.conductor.area.sqrt(),
                        close,
                    ),
                }
            };
            if !value.is_finite() {
                return Err(UnitError::LoopsTouch { a, b, neighbour: m });
            }
            out[(a, b)] = value;
        }
    }
    Ok(out)
}
