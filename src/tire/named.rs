//! The named load/deflection laws of the report's chapter 5 [R §V-1-3] (docs/model.md#chapter5),
//! all in the report's units (z in cm, F in N).
//!
//! * p1..p4 keep the static point (1.5 cm, 8500 N) and change the curvature
//!   (p1, p2 softening; p3, p4 hardening) [R §V-1-3-1];
//! * q1..q4 keep the stiffness 6000 N/cm at 8500 N and move the static deflection to
//!   1.1, 1.3, 1.7, 1.9 cm [R §V-1-3-2].

use super::LoadLaw;

/// (name, c1 N/cm, c2 N/cm², description).
pub const NAMED_LAWS: [(&str, f64, f64, &str); 8] = [
    (
        "p1",
        6333.0,
        -444.0,
        "softening, static point 1.5 cm / 8500 N",
    ),
    (
        "p2",
        5833.0,
        -111.0,
        "softening, static point 1.5 cm / 8500 N",
    ),
    (
        "p3",
        4833.0,
        555.0,
        "hardening, static point 1.5 cm / 8500 N",
    ),
    (
        "p4",
        4333.0,
        888.0,
        "hardening, static point 1.5 cm / 8500 N",
    ),
    (
        "q1",
        9454.0,
        -1570.0,
        "6000 N/cm at 8500 N, static deflection 1.1 cm",
    ),
    (
        "q2",
        7077.0,
        -414.0,
        "6000 N/cm at 8500 N, static deflection 1.3 cm",
    ),
    (
        "q3",
        4000.0,
        586.0,
        "6000 N/cm at 8500 N, static deflection 1.7 cm",
    ),
    (
        "q4",
        2947.0,
        803.0,
        "6000 N/cm at 8500 N, static deflection 1.9 cm",
    ),
];

/// A named law by name.
pub fn named_law(name: &str) -> Option<LoadLaw> {
    NAMED_LAWS
        .iter()
        .find(|(n, ..)| *n == name)
        .map(|&(_, c1, c2, _)| LoadLaw::from_cm(c1, c2, 0.0))
}

/// The names, for error messages.
pub fn named_law_names() -> String {
    NAMED_LAWS
        .iter()
        .map(|(n, ..)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The p laws pass through (1.5 cm, 8500 N) and the q laws have 6000 N/cm at 8500 N, at
    /// the deflections the report gives (to the rounding of its integer coefficients).
    #[test]
    fn named_laws_have_the_stated_static_points() {
        for p in ["p1", "p2", "p3", "p4"] {
            let law = named_law(p).unwrap();
            assert!(
                (law.force_n(0.015) - 8500.0).abs() < 5.0,
                "{p}: {}",
                law.force_n(0.015)
            );
        }
        for (q, z_cm) in [("q1", 1.1), ("q2", 1.3), ("q3", 1.7), ("q4", 1.9)] {
            let law = named_law(q).unwrap();
            let z = law.deflection_at_load_m(8500.0, 0.05).unwrap();
            assert!((z * 100.0 - z_cm).abs() < 0.01, "{q}: {} cm", z * 100.0);
            let k = law.stiffness_n_per_m(z) * 1e-2;
            assert!((k - 6000.0).abs() < 25.0, "{q}: {k} N/cm");
        }
        assert!(named_law("p5").is_none());
    }
}
