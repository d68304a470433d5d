use tirelab::sim::integrate::OdeSystem;
use tirelab::*;
fn main() {
    let truck = Truck::new(
        vehicle::Vehicle::fd20(),
        tire::TireSet::builtin("pneumatic").unwrap(),
    )
    .unwrap();
    let m = truck.model(&road::Course::single_obstacle(), 10.0);
    let eq = truck.equilibrium().unwrap();
    let y0 = eq.state();
    let n = 2_000_000;
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        let t = 0.3 + (i % 1000) as f64 * 1e-3; // crossing phase at 10 km/h
        let mut y = y0;
        y[0] += 1e-4 * ((i % 7) as f64);
        let f = m.rhs(t, &y);
        acc += f[3];
    }
    let el = t0.elapsed();
    println!(
        "{:.1} ns per rhs (crossing) {acc}",
        el.as_nanos() as f64 / n as f64
    );
    let t0 = std::time::Instant::now();
    for i in 0..n {
        let t = 3.0 + (i % 1000) as f64 * 1e-3; // free decay
        let mut y = y0;
        y[0] += 1e-4 * ((i % 7) as f64);
        let f = m.rhs(t, &y);
        acc += f[3];
    }
    let el = t0.elapsed();
    println!(
        "{:.1} ns per rhs (flat) {acc}",
        el.as_nanos() as f64 / n as f64
    );
}
