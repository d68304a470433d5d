use tirelab::*;
fn main() {
    let truck = Truck::new(
        vehicle::Vehicle::fd20(),
        tire::TireSet::builtin("pneumatic").unwrap(),
    )
    .unwrap();
    let p = sim::SimParams {
        contact_stats: false,
        ..Default::default()
    };
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let mut m = 0.0;
    for _ in 0..n {
        m += truck
            .sweep(
                &truck::default_speeds(),
                &p,
                &criteria::GammaRmsSettings::default(),
            )
            .unwrap()
            .mean_gamma_rms_ms2;
    }
    println!("{m}");
}
