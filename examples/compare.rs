use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::{Method, SimParams};
use tirelab::*;
fn main() {
    let refp = [
        0.813, 0.660, 1.396, 2.771, 3.660, 4.394, 3.289, 4.403, 4.549, 3.028, 2.635, 3.532, 4.132,
        4.129,
    ];
    let args: Vec<String> = std::env::args().collect();
    let method = match args.get(1).map(|s| s.as_str()) {
        Some("rk4") => Method::Rk4 {
            step_s: args[2].parse().unwrap(),
        },
        Some("dp") => Method::Dopri5 {
            tolerance: args[2].parse().unwrap(),
            max_step_s: args[3].parse().unwrap(),
            exact_output: false,
        },
        _ => Method::DEFAULT,
    };
    let params = SimParams {
        method,
        contact_stats: std::env::var("CS").is_ok(),
        ..Default::default()
    };
    for name in ["pneumatic", "solid", "mixed"] {
        let truck = Truck::new(
            vehicle::Vehicle::fd20(),
            tire::TireSet::builtin(name).unwrap(),
        )
        .unwrap();
        let mut el = std::time::Duration::from_secs(100);
        let mut s = None;
        for _ in 0..20 {
            let t0 = std::time::Instant::now();
            s = Some(
                truck
                    .sweep(
                        &truck::default_speeds(),
                        &params,
                        &GammaRmsSettings::default(),
                    )
                    .unwrap(),
            );
            el = el.min(t0.elapsed());
        }
        let s = s.unwrap();
        if name == "pneumatic" {
            let eq = &s.equilibrium;
            println!(
                "eq heave {:.3} mm pitch {:.4} mrad roll {:.4} mrad loads {:?} defl {:?}",
                eq.heave_m * 1e3,
                eq.pitch_rad * 1e3,
                eq.roll_rad * 1e3,
                eq.wheel_loads_n,
                eq.deflections_m.map(|d| d * 100.0)
            );
            for (i, g) in s.gamma_rms_ms2.iter().enumerate() {
                print!("{:.3}({:+.2}%) ", g, (g / refp[i] - 1.0) * 100.0);
            }
            println!();
        }
        println!(
            "{name}: mean {:.4} crit {} rhs {} time {:?}",
            s.mean_gamma_rms_ms2, s.critical_speed_kmh, s.rhs_evals, el
        );
    }
}
