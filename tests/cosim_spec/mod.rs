//! A scenario as a JSON spec for a co-simulation master outside skytop
//! (`tests/python/libcosim_agreement.py`, `tests/importers/`'s
//! `rust-fmi-cosim`): the packaged FMU file of each instance, its
//! parameters, the connections, the `set` actions, step, stop and the
//! recorded variables, all taken from the scenario as skytop runs it.

use std::path::Path;

use skytop::scenario::{split_var, ActionSpec, Scenario};

/// The spec of `scenario` with the FMUs in `fmu_dir`, recording `compared`
/// up to `stop`.
pub fn cosim_spec(
    scenario: &Scenario,
    fmu_dir: &Path,
    compared: &[&str],
    stop: f64,
) -> serde_json::Value {
    let instances: Vec<_> = scenario
        .instances
        .iter()
        .map(|i| {
            let params: serde_json::Map<_, _> = i
                .parameters
                .iter()
                .map(|(k, v)| (k.clone(), serde_json::to_value(v).expect("parameter value")))
                .collect();
            let fmu = fmu_dir.join(format!("{}.fmu", i.fmu));
            assert!(fmu.is_file(), "{} not packaged", fmu.display());
            serde_json::json!({ "name": i.name, "fmu": fmu, "parameters": params })
        })
        .collect();
    let connections: Vec<_> = scenario
        .connections
        .iter()
        .map(|c| {
            let (fi, fv) = split_var(&c.from).expect("connection from");
            let (ti, tv) = split_var(&c.to).expect("connection to");
            serde_json::json!([fi, fv, ti, tv])
        })
        .collect();
    let actions: Vec<_> = scenario
        .actions
        .iter()
        .map(|a| match a {
            ActionSpec::Set(s) => {
                let (inst, var) = split_var(&s.variable).expect("action variable");
                serde_json::json!({
                    "at": s.at, "instance": inst, "variable": var,
                    "value": serde_json::to_value(&s.value).expect("action value"),
                })
            }
            ActionSpec::Ramp(r) => panic!("ramp on {}: not compared", r.variable),
        })
        .collect();
    let record: Vec<_> = compared
        .iter()
        .map(|r| {
            let (i, v) = split_var(r).expect("recorded variable");
            serde_json::json!([i, v])
        })
        .collect();
    serde_json::json!({
        "instances": instances, "connections": connections, "actions": actions,
        "step": scenario.step, "stop": stop, "record": record,
    })
}
