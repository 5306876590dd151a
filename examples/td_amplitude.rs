//! Time-domain ζ against the initial offset: the difference from Floquet shrinks with the
//! amplitude (nonlinearity), which is what the time-domain route's tolerance accounts for.
use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::timedomain::time_domain_zeta;
fn main() {
    let model = Maglev::from_case(&Case::default_case());
    for v in [18.0, 40.0] {
        for off in [0.01, 0.005, 0.0025, 0.00125] {
            let e = time_domain_zeta(&model, v, off, 8.0).unwrap().unwrap();
            println!(
                "v={v} offset={off} zeta={:.7} spread={:.2e} rms={:.3e}",
                e.zeta, e.half_spread, e.relative_rms
            );
        }
    }
}
