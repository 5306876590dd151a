//! How the report's numbers move with the unstated pole pitch and with the coil coupling.
//! Run: cargo run --release --example pole_pitch_study
use maglev_damping::case::{Case, COIL_04_CASE_TOML};
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{critical_speeds, stability_curve, Method};
use maglev_damping::steady::steady_spectral;

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    let range = (0.05, 0.5);
    let speeds: Vec<f64> = (4..=30).map(|k| 2.0 * k as f64).collect();
    println!("case,pole_pitch_m,coupling,lift_20ms_n,ld_100ms,zeta_10,zeta_24,zeta_min,v_zeta_min,critical_speeds,lift_ripple_pp_10ms");
    for (name, text) in [("two-scm", None), ("coil-0.4m", Some(COIL_04_CASE_TOML))] {
        for tau in [1.5, 1.65, 1.8, 1.95, 2.1, 2.4] {
            for coupling in [true, false] {
                let base = match text {
                    Some(t) => Case::from_toml_str(t, name).unwrap(),
                    None => Case::default_case(),
                };
                let mut case = base.with_field("magnets.pole_pitch_m", tau).unwrap();
                case.guideway.coupling = coupling;
                let model = Maglev::from_case(&case);
                let pts = stability_curve(&model, &speeds, range, Method::Floquet);
                let z = |v: f64| {
                    pts.iter()
                        .find(|p| p.speed_m_s == v)
                        .and_then(|p| p.least_damped())
                        .map_or(f64::NAN, |m| m.zeta)
                };
                let (vmin, zmin) = pts
                    .iter()
                    .filter_map(|p| p.least_damped().map(|m| (p.speed_m_s, m.zeta)))
                    .fold((0.0, f64::MAX), |b, x| if x.1 < b.1 { x } else { b });
                let crit = critical_speeds(&model, &pts, range, Method::Floquet);
                let s10 = steady_spectral(&model, 10.0, 0.2);
                println!(
                    "{name},{tau},{coupling},{:.1},{:.2},{:.5},{:.5},{:.5},{vmin},{:?},{:.4}",
                    steady_spectral(&model, 20.0, 0.2).mean_lift(),
                    steady_spectral(&model, 100.0, 0.2).lift_to_drag(),
                    z(10.0),
                    z(24.0),
                    zmin,
                    crit.iter()
                        .map(|v| (v * 100.0).round() / 100.0)
                        .collect::<Vec<_>>(),
                    s10.lift_ripple.peak_to_peak_over_mean
                );
            }
        }
    }
}
