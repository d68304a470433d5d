//! `simulate`, `sweep`, `modes`, `stability` and `tire linearise`: requests and printing.

use tirelab::app::simulate::{self, SimulateRequest, Speeds, SweepRequest};
use tirelab::app::statics::{self as app_statics, StabilityRequest};
use tirelab::console::{self, note};
use tirelab::error::Error;
use tirelab::output::{self, Format};

use super::args::{ModesArgs, SimulateArgs, StabilityArgs, SweepArgs, TruckArgs, FRONT};
use super::{emit, warn};

pub fn simulate(a: SimulateArgs) -> Result<(), Error> {
    let req = SimulateRequest {
        front: FRONT,
        truck: a.truck.request(a.tire.as_deref()),
        speed_kmh: a.speed,
        numerics: a.num.numerics(),
        trace_csv: a.out.clone(),
        plot: a.plot.clone(),
    };
    let out = simulate::simulate(&req)?;
    warn(&out.warnings);
    let text = match a.format {
        Format::Table => output::simulate_table(&out.report),
        Format::Csv => output::simulate_csv(&out.report),
        Format::Json => output::json(&out.report),
    };
    console::out(&text)
}

pub fn sweep(a: SweepArgs) -> Result<(), Error> {
    let req = SweepRequest {
        front: FRONT,
        tires: a
            .tire
            .as_ref()
            .map(|t| t.split(',').map(str::to_string).collect()),
        truck: a.truck.request(None),
        speeds: Speeds::Text(a.speeds.clone()),
        numerics: a.num.numerics(),
        plot: a.plot.clone(),
        progress: true,
    };
    let out = simulate::sweep(&req)?;
    warn(&out.warnings);
    let text = match a.out.format {
        Format::Table => output::sweep_table(&out.reports),
        Format::Csv => output::sweep_csv(&out.reports),
        Format::Json => output::sweep_json(&out.reports),
    };
    emit(&text, a.out.out.as_ref())?;
    if let Some(path) = &a.plot {
        if a.out.out.is_some() || a.out.format == Format::Table {
            note(&format!("plot written to {}", path.display()));
        }
    }
    Ok(())
}

pub fn modes(a: ModesArgs) -> Result<(), Error> {
    let (truck, m) = app_statics::modes(FRONT, &a.truck.request(a.tire.as_deref()))?;
    let text = match a.out.format {
        Format::Table => output::modes_table(&truck.tires.name, &m),
        Format::Csv => output::modes_csv(&m),
        Format::Json => output::json(&serde_json::json!({ "tire": truck.tires.name, "modal": m })),
    };
    emit(&text, a.out.out.as_ref())
}

pub fn stability(a: StabilityArgs) -> Result<(), Error> {
    let s = app_statics::stability(&StabilityRequest {
        front: FRONT,
        tire: a.tire.clone(),
        vehicle: a.vehicle.clone(),
        model: a.model.clone(),
        payload_kg: a.payload_kg,
        lift_m: a.lift_m,
    })?;
    let text = match a.out.format {
        Format::Table => s.to_table(),
        Format::Csv => s.to_csv(),
        Format::Json => output::json(&s),
    };
    emit(&text, a.out.out.as_ref())
}

pub fn linearise(name: Option<&str>, truck: &TruckArgs) -> Result<(), Error> {
    console::out(&app_statics::tire_linearise(FRONT, &truck.request(name))?)
}
