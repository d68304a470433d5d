use tirelab::sim::integrate::{integrate, Method};
use tirelab::*;
fn main() {
    let v: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(10.0);
    let tol: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1e-6);
    let truck = Truck::new(
        vehicle::Vehicle::fd20(),
        tire::TireSet::builtin("pneumatic").unwrap(),
    )
    .unwrap();
    let m = truck.model(&road::Course::single_obstacle(), v);
    let eq = truck.equilibrium().unwrap();
    let t_end = m.course.duration_s(m.speed_m_s, 1.675);
    let t0 = m.quiet_until_s(&eq.state()).unwrap();
    let mut steps = vec![];
    let st = integrate(
        &m,
        t0,
        eq.state(),
        t_end,
        Method::Dopri5 {
            tolerance: tol,
            max_step_s: 0.02,
            exact_output: false,
        },
        &tirelab::sim::run::STATE_SCALE,
        |_, _| Ok(()),
        |d| steps.push((d.t0, d.h)),
    )
    .unwrap();
    println!("{st:?} t0 {t0} t_end {t_end}");
    // histogram of steps per 0.1 s
    let mut bins = vec![0; (t_end * 10.0) as usize + 1];
    for (t, _) in &steps {
        bins[(t * 10.0) as usize] += 1;
    }
    for (i, b) in bins.iter().enumerate() {
        if *b > 0 {
            print!("{:.1}:{} ", i as f64 / 10.0, b);
        }
    }
    println!();
    let xf = |t: f64| m.front_x_m(t);
    println!(
        "front at obstacle t={:.3}, rear at obstacle t={:.3}",
        (0.0 - m.x0_m) / m.speed_m_s,
        (1.675 - m.x0_m) / m.speed_m_s
    );
    let _ = xf;
}
