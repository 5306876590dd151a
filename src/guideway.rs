//! The loop-coil guideway: coil geometry, resistance, self and mutual inductances.
//!
//! Coil `j` is a rectangular loop centred at `x = j p` in the plane `z = 0` (p = coil pitch).
//! From the geometry:
//! - resistance `R = perimeter / (σ A)` (DC, conductor centre-line length);
//! - self inductance `L0` of the thick loop with the conductor replaced by its geometric mean
//!   distance (square section: 0.44705 × side), see [`crate::inductance::rect_self_inductance`];
//! - mutual inductances `L_m` between coil 0 and coil m (filament loops, m = 1, 2, ...), kept
//!   while `|L_m| >= tol · L0`; with `guideway.close_conductors` averaged over both square
//!   conductor sections instead ([`crate::network::close`], bars model: the nearest
//!   neighbours of the report's coils are 1.06 cm apart for 8.9 cm conductors); the window inductance matrix is the symmetric Toeplitz matrix
//!   `L_jk = L_{|j-k|}`.
//!
//! With coupling, a coil row excited by the travelling pattern `e^{iωt}` with coil `j` lagging by
//! `jT` sees the inductance symbol `Λ(ω) = L0 + 2 Σ_m L_m cos(ω m T)` ([`Guideway::symbol`]).

use crate::case::GuidewaySpec;
use crate::geometry::RectLoop;
use crate::inductance::{gmd_square, mutual_loops, rect_self_inductance};
use crate::network::close::{section_averaged_mutual, CloseConductors};
use crate::network::loops::PlaneLoop;
use faer::Mat;
use nalgebra::Point3;

/// Safety cap on the number of neighbour mutual inductances computed.
const MAX_NEIGHBOURS: usize = 400;

/// Electrical and geometric description of the endless coil rows.
///
/// Every row is the same row of coils shifted laterally to `y = rows_y[r]`; the single-row
/// routes work on `coil` (coil 0 of row 0), multi-row callers go through
/// [`crate::model::Maglev::row`].
#[derive(Clone, Debug)]
pub struct Guideway {
    /// Coil 0 of row 0 (centred at `(0, rows_y[0], 0)`), conductor centre line.
    pub coil: RectLoop,
    /// Lateral positions of the coil rows (m); rows are not coupled to each other.
    pub rows_y: Vec<f64>,
    /// Coil pitch p = length + spacing (m).
    pub pitch: f64,
    /// Resistance of one coil (Ω).
    pub resistance: f64,
    /// Self inductance of one coil (H).
    pub self_inductance: f64,
    /// Mutual inductance to the m-th neighbour, `neighbour_mutuals[m-1] = L_m` (H); empty when
    /// coupling is off.
    pub neighbour_mutuals: Vec<f64>,
}

impl Guideway {
    /// Build the guideway electrics from the case geometry; `tol` bounds the neglected `|L_m|/L0`.
    pub fn from_spec(spec: &GuidewaySpec, tol: f64) -> Guideway {
        let rows_y = if spec.rows_y_m.is_empty() {
            vec![0.0]
        } else {
            spec.rows_y_m.clone()
        };
        let coil = RectLoop::new(
            Point3::new(0.0, rows_y[0], 0.0),
            spec.coil_length_m,
            spec.coil_width_m,
        );
        let pitch = spec.coil_length_m + spec.coil_spacing_m;
        let resistance = coil.perimeter() / (spec.conductivity_s_m * spec.conductor_area_m2);
        let gmd = gmd_square(spec.conductor_area_m2.sqrt());
        let self_inductance = rect_self_inductance(spec.coil_length_m, spec.coil_width_m, gmd);
        let mut neighbour_mutuals = Vec::new();
        if spec.coupling {
            let base = coil.segments();
            let side = spec.conductor_area_m2.sqrt();
            let plane = PlaneLoop::from_rect(&coil);
            for m in 1..=MAX_NEIGHBOURS {
                let neighbour = coil.shifted_x(m as f64 * pitch);
                let lm = if spec.close_conductors {
                    let other = PlaneLoop::from_rect(&neighbour);
                    let opts = CloseConductors::default();
                    section_averaged_mutual(&plane, side, &other, side, &opts)
                } else {
                    mutual_loops(&base, &neighbour.segments())
                };
                if lm.abs() < tol * self_inductance {
                    break;
                }
                neighbour_mutuals.push(lm);
            }
        }
        Guideway {
            coil,
            rows_y,
            pitch,
            resistance,
            self_inductance,
            neighbour_mutuals,
        }
    }

    /// Time constant L0 / R of an isolated coil (s).
    pub fn time_constant(&self) -> f64 {
        self.self_inductance / self.resistance
    }

    /// Coil `j` of the row.
    pub fn coil_at(&self, j: i64) -> RectLoop {
        self.coil.shifted_x(j as f64 * self.pitch)
    }

    /// Mutual inductance between coils `j` and `k` (self inductance when equal) (H).
    pub fn coupling(&self, j: i64, k: i64) -> f64 {
        let m = (j - k).unsigned_abs() as usize;
        match m {
            0 => self.self_inductance,
            _ => self.neighbour_mutuals.get(m - 1).copied().unwrap_or(0.0),
        }
    }

    /// Inductance symbol `Λ(ω) = L0 + 2 Σ_m L_m cos(ω m T)` of the travelling excitation (H).
    pub fn symbol(&self, omega: f64, period: f64) -> f64 {
        let mut sum = self.self_inductance;
        for (k, lm) in self.neighbour_mutuals.iter().enumerate() {
            sum += 2.0 * lm * (omega * (k + 1) as f64 * period).cos();
        }
        sum
    }

    /// The slowest decay time of free currents in the endless row, `max_ω Λ(ω) / R` (s).
    pub fn slowest_time_constant(&self) -> f64 {
        // Λ is 2π/T-periodic in ω; sample one period in θ = ωT densely.
        let n = 512;
        (0..=n)
            .map(|k| self.symbol(std::f64::consts::PI * k as f64 / n as f64, 1.0))
            .fold(f64::MIN, f64::max)
            / self.resistance
    }

    /// Toeplitz inductance matrix of `n` consecutive coils (H).
    pub fn window_matrix(&self, n: usize) -> Mat<f64> {
        Mat::from_fn(n, n, |j, k| self.coupling(j as i64, k as i64))
    }
}
