use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::stability::{floquet::floquet_modes, linear::LinearModel};
use maglev_damping::steady::{equilibrium_gap, Equilibrium};
fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    let args: Vec<String> = std::env::args().collect();
    let case = match args.get(1) { Some(p) => Case::from_path(std::path::Path::new(p)).unwrap(), None => Case::default_case() };
    let model = Maglev::from_case(&case);
    for v in [5.0, 10.0, 15.0, 18.0, 20.0, 25.0, 30.0, 40.0, 60.0, 100.0] {
        let t0 = std::time::Instant::now();
        let Equilibrium::Found { gap, stiffness } = equilibrium_gap(&model, v, 0.05, 0.5) else { println!("{v}: none"); continue };
        let t1 = t0.elapsed();
        let w = (stiffness / model.vehicle.mass).sqrt();
        let lin = LinearModel::new(&model, v, gap);
        let r = floquet_modes(&lin, w, 1e-10).unwrap();
        let m = &r.modes[0];
        println!("v={v:5} gap={gap:.5} fqs={:.4} n={} zeta={:+.6} f={:.4} part={:.3} ru={:.3} liou={:.1e}  t_eq={:?} t={:?}", w/6.2832, r.dim, m.zeta, m.frequency_hz, m.participation, m.runner_up, r.liouville_residual, t1, t0.elapsed()-t1);
    }
}
