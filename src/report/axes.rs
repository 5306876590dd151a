//! Axis ranges and tick labels.
//!
//! * [`data_range`] takes the finite extent of some values; [`padded`] widens it by a fraction
//!   on each side and turns a degenerate extent (one value, all values equal, or no values)
//!   into a usable one, so that drawing never meets an empty coordinate range.
//! * [`TickFormat`] prints tick values rounded to the axis resolution, so that a tick at
//!   `0.1 + 0.2` reads `0.3`, with trailing zeros trimmed and scientific notation for very
//!   large or very small magnitudes.

/// Fraction of the data span added on each side of an automatic range.
pub const PAD_FRACTION: f64 = 0.04;

/// Smallest and largest finite value, or `None` if there is none.
pub fn data_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `range` widened by `frac` of its span on each side; a degenerate or missing range becomes
/// one of nonzero width around its value (or (0, 1) when there is no data).
pub fn padded(range: Option<(f64, f64)>, frac: f64) -> (f64, f64) {
    match range {
        None => (0.0, 1.0),
        Some((lo, hi)) if hi - lo > 0.0 && (hi - lo).is_finite() => {
            let pad = frac * (hi - lo);
            (lo - pad, hi + pad)
        }
        Some((lo, _)) => {
            let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo - half, lo + half)
        }
    }
}

/// A user range if it is valid (finite, increasing), otherwise the padded data range.
pub fn choose_range(user: Option<(f64, f64)>, data: Option<(f64, f64)>) -> (f64, f64) {
    match user {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && hi > lo => (lo, hi),
        Some((lo, _)) if lo.is_finite() => padded(Some((lo, lo)), PAD_FRACTION),
        _ => padded(data, PAD_FRACTION),
    }
}

/// Tick-label formatter for an axis spanning `lo..hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickFormat {
    /// Resolution the labels are rounded to (a power of ten well below the tick step).
    quantum: f64,
    /// Decimals printed in fixed notation before trimming.
    decimals: usize,
    /// Whether labels use scientific notation.
    scientific: bool,
}

impl TickFormat {
    /// Formatter for an axis spanning `lo..hi` (in either order).
    pub fn new(lo: f64, hi: f64) -> Self {
        let span = (hi - lo).abs();
        let span = if span > 0.0 && span.is_finite() {
            span
        } else {
            lo.abs().max(1.0)
        };
        // Ticks are multiples of 1, 2 or 5 times a power of ten at least span/20: three decimal
        // digits below the span's leading digit resolve them.
        let exp = span.log10().floor() as i32 - 3;
        let quantum = 10f64.powi(exp);
        let mag = lo.abs().max(hi.abs());
        let scientific = mag >= 1e5 || (mag < 1e-3 && mag > 0.0);
        TickFormat {
            quantum,
            decimals: (-exp).max(0) as usize,
            scientific,
        }
    }

    /// The label for tick value `v`.
    pub fn format(&self, v: f64) -> String {
        if !v.is_finite() {
            return format!("{v}");
        }
        let r = (v / self.quantum).round() * self.quantum;
        if r == 0.0 {
            return "0".to_string();
        }
        if self.scientific {
            let exp = r.abs().log10().floor() as i32;
            let digits = (exp - self.quantum.log10().round() as i32).clamp(0, 15) as usize;
            let s = format!("{r:.digits$e}");
            let (mant, e) = s.split_once('e').unwrap_or((&s, "0"));
            format!("{}e{e}", trim_zeros(mant))
        } else {
            trim_zeros(&format!("{r:.*}", self.decimals)).to_string()
        }
    }

    /// Labels this formatter gives to a few values across `lo..hi` (to size label areas).
    pub fn sample_labels(&self, lo: f64, hi: f64) -> Vec<String> {
        (0..=10)
            .map(|i| self.format(lo + (hi - lo) * i as f64 / 10.0))
            .collect()
    }
}

/// `1.500` -> `1.5`, `2.000` -> `2`; integers are returned unchanged.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_handle_degenerate_data() {
        assert_eq!(
            data_range([f64::NAN, 2.0, -1.0, f64::INFINITY]),
            Some((-1.0, 2.0))
        );
        assert_eq!(data_range(Vec::<f64>::new()), None);
        assert_eq!(padded(None, 0.1), (0.0, 1.0));
        assert_eq!(padded(Some((0.0, 0.0)), 0.1), (-1.0, 1.0));
        let (lo, hi) = padded(Some((5.0, 5.0)), 0.1);
        assert!(lo < 5.0 && hi > 5.0);
        assert_eq!(padded(Some((0.0, 10.0)), 0.1), (-1.0, 11.0));
        assert_eq!(
            choose_range(Some((1.0, 1.0)), None),
            padded(Some((1.0, 1.0)), 0.0)
        );
        assert_eq!(choose_range(Some((0.0, 2.0)), Some((5.0, 6.0))), (0.0, 2.0));
    }

    #[test]
    fn tick_labels_are_clean() {
        let f = TickFormat::new(0.0, 1.0);
        assert_eq!(f.format(0.1 + 0.2), "0.3");
        assert_eq!(f.format(1.0), "1");
        assert_eq!(f.format(-0.25), "-0.25");
        assert_eq!(f.format(1e-17), "0");
        let f = TickFormat::new(0.0, 500.0);
        assert_eq!(f.format(150.00000000000003), "150");
        let f = TickFormat::new(0.0, 2e6);
        assert_eq!(f.format(1.5e6), "1.5e6");
        let f = TickFormat::new(0.0, 4e-4);
        assert_eq!(f.format(3.0000000000000004e-4), "3e-4");
        assert_eq!(f.format(2.5e-4), "2.5e-4");
    }
}
