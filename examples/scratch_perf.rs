use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_point, Method};
use maglev_damping::stability::floquet::floquet_modes;
use maglev_damping::stability::hill::hill_modes;
use maglev_damping::stability::linear::LinearModel;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, Equilibrium};
use std::time::Instant;
fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    let model = Maglev::from_case(&Case::default_case());
    for v in [5.0, 10.0, 25.0, 60.0] {
        let t = Instant::now();
        let s = steady_spectral(&model, v, 0.2);
        let t_ss = t.elapsed();
        let t = Instant::now();
        let Equilibrium::Found { gap, stiffness } = equilibrium_gap(&model, v, 0.05, 0.5) else { continue };
        let t_eq = t.elapsed();
        let w = (stiffness / model.vehicle.mass).sqrt();
        let t = Instant::now();
        let lin = LinearModel::new(&model, v, gap);
        let t_lin = t.elapsed();
        let mut a = vec![0.0; lin.dim() * lin.dim()];
        let t = Instant::now();
        for k in 0..100 { lin.fill_matrix(k as f64 * 1e-4, &mut a); }
        let t_fill = t.elapsed() / 100;
        let t = Instant::now();
        let r = floquet_modes(&lin, w, 1e-11).unwrap();
        let t_fl = t.elapsed();
        let t = Instant::now();
        let h = hill_modes(&model, v, gap, 4, None, w).unwrap();
        let t_h = t.elapsed();
        let t = Instant::now();
        let p = stability_point(&model, v, (0.05, 0.5), Method::Floquet);
        let t_pt = t.elapsed();
        println!("v={v} lift={:.3} gap={gap:.12} k={stiffness:.6e} dim={} zetaF={:.12} zetaH={:.12} | ss {:?} eq {:?} lin {:?} fill {:?} floq {:?} hill {:?} point {:?} {}", s.mean_lift(), r.dim, r.modes[0].zeta, h[0].zeta, t_ss, t_eq, t_lin, t_fill, t_fl, t_h, t_pt, p.least_damped().unwrap().zeta);
    }
}
