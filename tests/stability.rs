//! Tilt-table statics and stability [conv §9].

use tirelab::statics::{self, Direction, Support};
use tirelab::tire::TireSet;
use tirelab::vehicle::Vehicle;

#[test]
fn print_all() {
    for set in ["pneumatic", "solid", "mixed"] {
        let t = TireSet::builtin(set).unwrap();
        let s = statics::stability(&Vehicle::fd20(), &t, 2000.0, 3.0).unwrap();
        println!("{}", serde_json::to_string(&s).unwrap());
    }
    let t = TireSet::builtin("pneumatic").unwrap();
    let v = Vehicle::fd20();
    let sup = Support::new(&v, &t).unwrap();
    for d in [Direction::LeftUp, Direction::RightUp] {
        println!("{:?}", sup.envelope(d).unwrap());
    }
}
