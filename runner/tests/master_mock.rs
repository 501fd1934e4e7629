//! The master algorithm against pure-Rust mock slaves (no FMU).

use std::sync::{Arc, Mutex};

use skytop::master::{
    to_seconds, to_ticks, Action, ActionKind, Connection, Coupling, EventLocation, Master,
    MasterConfig, Observer, Slave, Ticks, Value, View, Watch,
};
use skytop::mock::{Oscillator, Sampler};

/// Records the sampler's samples: a shared view, since the master owns the slaves.
struct Crossings {
    /// Times at which the oscillator's z changed sign (communication points).
    times: Arc<Mutex<Vec<f64>>>,
    last: Option<f64>,
}

impl Observer for Crossings {
    fn observe(&mut self, t: Ticks, view: &mut View<'_>) -> anyhow::Result<()> {
        let z_ref = view.slave(0).lookup("z")?;
        let z = view.slave(0).get(z_ref)?.as_f64();
        if let Some(prev) = self.last {
            if (prev < 0.0 && z >= 0.0) || (prev > 0.0 && z <= 0.0) {
                self.times
                    .lock()
                    .map_err(|_| anyhow::anyhow!("poisoned"))?
                    .push(to_seconds(t));
            }
        }
        self.last = Some(z);
        Ok(())
    }
}

struct Setup {
    master: Master,
    crossings: Arc<Mutex<Vec<f64>>>,
    osc: Oscillator,
}

const F_HZ: f64 = 10.88; // the live motor's natural frequency
const ZETA: f64 = 0.01;
const PHASE: f64 = 0.3;

fn setup(osc: Oscillator, stop_s: f64, max_step_s: f64, tolerance: Option<Ticks>) -> Setup {
    let z = osc.lookup("z").expect("z");
    let x = Sampler::new("controller").lookup("x").expect("x");
    let config = MasterConfig {
        start: 0,
        stop: to_ticks(stop_s),
        max_step: to_ticks(max_step_s),
        event: tolerance.map(|tolerance| EventLocation { var: z, tolerance }),
        coupling: Coupling::GaussSeidel,
    };
    let slaves: Vec<Box<dyn Slave>> =
        vec![Box::new(osc.clone()), Box::new(Sampler::new("controller"))];
    let connections = vec![Connection {
        from: (0, z),
        to: (1, x),
    }];
    let master = Master::new(slaves, connections, vec![], config).expect("master");
    Setup {
        master,
        crossings: Arc::new(Mutex::new(Vec::new())),
        osc,
    }
}

fn run(s: &mut Setup) -> skytop::master::Stats {
    s.master.initialize(&[]).expect("init");
    let mut obs = Crossings {
        times: s.crossings.clone(),
        last: None,
    };
    s.master.run(&mut obs, &mut |_| {}).expect("run")
}

#[test]
fn crossings_located_to_the_tolerance() {
    let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
    let mut s = setup(osc, 2.0, 1e-3, Some(1));
    let stats = run(&mut s);
    let exact = s.osc.crossings(0.0, 2.0);
    let found = s.crossings.lock().expect("lock").clone();
    // 2 crossings per cycle: 2 s × 10.88 Hz × 2 = 43.5.
    assert_eq!(found.len(), exact.len());
    assert_eq!(stats.crossings as usize, exact.len());
    for (f, e) in found.iter().zip(&exact) {
        // The communication point is the right end of a bracket ≤ 1 tick wide,
        // rounded to ticks: within 2 ns of the analytic instant (1 ns bracket +
        // the float evaluation of the analytic time).
        assert!(
            f - e >= -1e-9 && f - e <= 2e-9,
            "found {f}, exact {e}, diff {}",
            f - e
        );
    }
    // Step count: 2000 max steps plus one extra communication point per
    // crossing (the crossing splits a step in two).
    assert_eq!(stats.steps as usize, 2000 + exact.len());
    // Illinois converges in a handful of trial steps per crossing.
    let per_crossing = stats.rejected_steps as f64 / exact.len() as f64;
    assert!(
        per_crossing <= 8.0,
        "{per_crossing} rejected steps per crossing"
    );
}

#[test]
fn looser_tolerance_gives_fewer_trials() {
    let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
    let mut tight = setup(osc.clone(), 1.0, 1e-3, Some(1));
    let mut loose = setup(osc, 1.0, 1e-3, Some(to_ticks(1e-5)));
    let a = run(&mut tight);
    let b = run(&mut loose);
    assert_eq!(a.crossings, b.crossings);
    assert!(
        b.rejected_steps < a.rejected_steps,
        "{} vs {}",
        b.rejected_steps,
        a.rejected_steps
    );
    let exact = loose.osc.crossings(0.0, 1.0);
    let found = loose.crossings.lock().expect("lock").clone();
    for (f, e) in found.iter().zip(&exact) {
        // Right end of a bracket at most 10 µs wide.
        assert!(
            f - e >= -1e-9 && f - e <= 1e-5 + 1e-9,
            "found {f}, exact {e}"
        );
    }
}

#[test]
fn controller_samples_at_the_crossing() {
    // The sampler (controller) must see z ≈ 0 at every crossing point: with
    // |dz/dt| ≤ 2π·10.88·1e-3 m/s ≈ 0.068 m/s, 1 ns off gives < 1e-10 m.
    let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
    let mut s = setup(osc, 1.0, 1e-3, Some(1));
    run(&mut s);
    let found = s.crossings.lock().expect("lock").clone();
    assert!(!found.is_empty());
    let slaves = s.master.into_slaves();
    assert_eq!(slaves.len(), 2);
    // Re-evaluate z at the found points on a fresh oscillator.
    let fresh = Oscillator::new("stand", F_HZ, ZETA, PHASE);
    for t in &found {
        assert!(fresh.z_at(*t).abs() < 1e-10, "z({t}) = {}", fresh.z_at(*t));
    }
}

#[test]
fn fixed_step_fallback_without_state_support() {
    let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE).without_state();
    let mut s = setup(osc, 2.0, 1e-3, Some(1));
    let stats = run(&mut s);
    assert!(!stats.event_location);
    // Exactly the fixed steps, none rolled back.
    assert_eq!(stats.steps, 2000);
    assert_eq!(stats.rejected_steps, 0);
    // Crossings are still counted, on the fixed grid.
    let exact = s.osc.crossings(0.0, 2.0);
    assert_eq!(stats.crossings as usize, exact.len());
    let found = s.crossings.lock().expect("lock").clone();
    for (f, e) in found.iter().zip(&exact) {
        // First grid point after the crossing: within one 1 ms step.
        assert!(f - e >= 0.0 && f - e <= 1e-3 + 1e-9, "found {f}, exact {e}");
        // And on the 1 ms grid (time from ticks, no float drift).
        assert_eq!(to_ticks(*f) % to_ticks(1e-3), 0);
    }
}

#[test]
fn event_located_agrees_with_fine_fixed_step() {
    // 10 µs fixed steps locate each crossing to within 10 µs; the event-located
    // run with 1 ms max steps must agree to that bound.
    let located = {
        let mut s = setup(
            Oscillator::new("stand", F_HZ, ZETA, PHASE),
            0.5,
            1e-3,
            Some(1),
        );
        run(&mut s);
        let v = s.crossings.lock().expect("lock").clone();
        v
    };
    let fine = {
        let mut s = setup(
            Oscillator::new("stand", F_HZ, ZETA, PHASE).without_state(),
            0.5,
            1e-5,
            Some(1),
        );
        let st = run(&mut s);
        assert_eq!(st.steps, 50_000);
        let v = s.crossings.lock().expect("lock").clone();
        v
    };
    assert_eq!(located.len(), fine.len());
    for (a, b) in located.iter().zip(&fine) {
        assert!(
            (b - a) >= -1e-9 && (b - a) <= 1e-5 + 1e-9,
            "located {a}, fine {b}"
        );
    }
}

#[test]
fn no_event_location_is_plain_fixed_step() {
    let mut s = setup(Oscillator::new("stand", F_HZ, ZETA, PHASE), 1.0, 1e-3, None);
    let stats = run(&mut s);
    assert_eq!(stats.steps, 1000);
    assert_eq!(stats.crossings, 0);
    assert_eq!(stats.do_step_calls, 2000); // two slaves
}

/// Reads `u` of the oscillator at every communication point.
struct InputLog(Arc<Mutex<Vec<(Ticks, f64, bool)>>>);

impl Observer for InputLog {
    fn observe(&mut self, t: Ticks, view: &mut View<'_>) -> anyhow::Result<()> {
        let u = view.slave(0).lookup("u")?;
        let e = view.slave(0).lookup("enable")?;
        let uv = view.slave(0).get(u)?.as_f64();
        let ev = view.slave(0).get(e)?.as_f64() != 0.0;
        self.0
            .lock()
            .map_err(|_| anyhow::anyhow!("poisoned"))?
            .push((t, uv, ev));
        Ok(())
    }
}

#[test]
fn timed_set_and_ramp_actions_land_on_their_times() {
    let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
    let u = osc.lookup("u").expect("u");
    let enable = osc.lookup("enable").expect("enable");
    let actions = vec![
        // A set at a time off the 1 ms grid: the master must land on it.
        Action {
            slave: 0,
            var: enable,
            kind: ActionKind::Set {
                at: to_ticks(0.2505),
                value: Value::Boolean(true),
            },
        },
        Action {
            slave: 0,
            var: u,
            kind: ActionKind::Ramp {
                from: to_ticks(0.1),
                to: to_ticks(0.3),
                v0: 1.0,
                v1: 3.0,
            },
        },
    ];
    let config = MasterConfig {
        start: 0,
        stop: to_ticks(0.5),
        max_step: to_ticks(1e-3),
        event: None,
        coupling: Coupling::GaussSeidel,
    };
    let mut master = Master::new(vec![Box::new(osc)], vec![], actions, config).expect("master");
    master.initialize(&[]).expect("init");
    let log = Arc::new(Mutex::new(Vec::new()));
    master
        .run(&mut InputLog(log.clone()), &mut |_| {})
        .expect("run");
    let log = log.lock().expect("lock");
    // 500 grid steps + the extra point at 0.2505 s.
    assert_eq!(log.len(), 1 + 501);
    // Actions are applied before the step from t, so the value set at t is
    // observed from the next communication point on.
    let at = |t: f64| {
        log.iter()
            .find(|r| r.0 == to_ticks(t))
            .copied()
            .expect("point")
    };
    assert!(!at(0.2505).2);
    assert!(at(0.251).2);
    assert!(!at(0.25).2);
    // The ramp value applied at 0.2 s (midway) is 2.0, seen at 0.201 s.
    assert!((at(0.201).1 - 2.0).abs() < 1e-12);
    assert_eq!(at(0.05).1, 0.0); // before the ramp: untouched
    assert_eq!(at(0.4).1, 3.0); // held at the end value
}

#[test]
fn master_rejects_bad_configuration() {
    let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
    let v = osc.lookup("enable").expect("enable");
    let bad_event = MasterConfig {
        start: 0,
        stop: 10,
        max_step: 1,
        event: Some(EventLocation {
            var: v,
            tolerance: 1,
        }),
        coupling: Coupling::GaussSeidel,
    };
    let e = Master::new(vec![Box::new(osc.clone())], vec![], vec![], bad_event)
        .expect_err("Boolean event");
    assert!(e.to_string().contains("Real"), "{e}");
    let bad_step = MasterConfig {
        start: 0,
        stop: 10,
        max_step: 0,
        event: None,
        coupling: Coupling::GaussSeidel,
    };
    assert!(Master::new(vec![Box::new(osc)], vec![], vec![], bad_step).is_err());
}

/// The sampler's input (its `y` after a step) and the oscillator's output
/// `name` at every communication point.
struct Handover(&'static str, Vec<(f64, f64)>);

impl Observer for Handover {
    fn observe(&mut self, _t: Ticks, view: &mut View<'_>) -> anyhow::Result<()> {
        let out = view.slave(0).lookup(self.0)?;
        let y = view.slave(1).lookup("y")?;
        let a = view.slave(0).get(out)?.as_f64();
        let b = view.slave(1).get(y)?.as_f64();
        self.1.push((a, b));
        Ok(())
    }
}

#[test]
fn the_next_slave_gets_the_stands_outputs_of_the_accepted_step() {
    // The event signal is read in one call with the stand → controller
    // outputs; the controller must still get the values of the accepted
    // stand step (not of a rolled-back trial), bit for bit, whether the
    // signal is one of those outputs (z) or not (v).
    for name in ["z", "v"] {
        let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
        let z = osc.lookup("z").expect("z");
        let from = osc.lookup(name).expect("output");
        let x = Sampler::new("controller").lookup("x").expect("x");
        let config = MasterConfig {
            start: 0,
            stop: to_ticks(0.5),
            max_step: to_ticks(1e-3),
            event: Some(EventLocation {
                var: z,
                tolerance: 1,
            }),
            coupling: Coupling::GaussSeidel,
        };
        let slaves: Vec<Box<dyn Slave>> = vec![Box::new(osc), Box::new(Sampler::new("controller"))];
        let connections = vec![Connection {
            from: (0, from),
            to: (1, x),
        }];
        let mut master = Master::new(slaves, connections, vec![], config).expect("master");
        master.initialize(&[]).expect("init");
        let mut obs = Handover(name, Vec::new());
        let stats = master.run(&mut obs, &mut |_| {}).expect("run");
        assert!(stats.crossings > 5 && stats.rejected_steps > 0, "{stats:?}");
        // From the first step on (the start point precedes any step).
        for (k, (a, b)) in obs.1.iter().enumerate().skip(1) {
            assert_eq!(a.to_bits(), b.to_bits(), "{name}, point {k}: {a} vs {b}");
        }
    }
}

/// Forwards to a slave and counts the calls that read Real values.
struct Counted {
    inner: Box<dyn Slave>,
    real_reads: Arc<Mutex<u64>>,
}

impl Counted {
    fn count(&self, ty: skytop::fmu::VarType) {
        if ty == skytop::fmu::VarType::Real {
            *self.real_reads.lock().expect("lock") += 1;
        }
    }
}

impl Slave for Counted {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn capabilities(&self) -> skytop::master::Capabilities {
        self.inner.capabilities()
    }
    fn lookup(&self, name: &str) -> anyhow::Result<skytop::master::VarRef> {
        self.inner.lookup(name)
    }
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> anyhow::Result<()> {
        self.inner.setup_experiment(start, stop)
    }
    fn enter_initialization_mode(&mut self) -> anyhow::Result<()> {
        self.inner.enter_initialization_mode()
    }
    fn exit_initialization_mode(&mut self) -> anyhow::Result<()> {
        self.inner.exit_initialization_mode()
    }
    fn do_step(&mut self, t: f64, h: f64) -> anyhow::Result<skytop::fmu::StepOutcome> {
        self.inner.do_step(t, h)
    }
    fn get(&mut self, var: skytop::master::VarRef) -> anyhow::Result<Value> {
        self.count(var.ty);
        self.inner.get(var)
    }
    fn set(&mut self, var: skytop::master::VarRef, value: Value) -> anyhow::Result<()> {
        self.inner.set(var, value)
    }
    fn get_f64s(
        &mut self,
        ty: skytop::fmu::VarType,
        vrs: &[u32],
        out: &mut [f64],
    ) -> anyhow::Result<()> {
        self.count(ty);
        self.inner.get_f64s(ty, vrs, out)
    }
    fn save_state(&mut self) -> anyhow::Result<skytop::master::SavedState> {
        self.inner.save_state()
    }
    fn restore_state(&mut self, state: &skytop::master::SavedState) -> anyhow::Result<()> {
        self.inner.restore_state(state)
    }
    fn terminate(&mut self) -> anyhow::Result<()> {
        self.inner.terminate()
    }
}

/// The oscillator's z, v, u_out and enable and the sampler's y and x at
/// every point: through watches, or read directly from the slaves.
enum Rows {
    Watched(Vec<(Watch, usize)>, Vec<Vec<f64>>),
    Direct(Vec<(usize, skytop::master::VarRef)>, Vec<Vec<f64>>),
}

impl Observer for Rows {
    fn observe(&mut self, _t: Ticks, view: &mut View<'_>) -> anyhow::Result<()> {
        let mut row = Vec::new();
        match self {
            Rows::Watched(watches, rows) => {
                for (w, n) in watches.iter() {
                    let mut buf = vec![0.0; *n];
                    view.read(w, &mut buf)?;
                    row.extend(buf);
                }
                rows.push(row);
            }
            Rows::Direct(vars, rows) => {
                for &(i, v) in vars.iter() {
                    row.push(view.slave(i).get(v)?.as_f64());
                }
                rows.push(row);
            }
        }
        Ok(())
    }
}

#[test]
fn each_slave_is_read_once_per_step_and_as_if_read_directly() {
    for tolerance in [None, Some(1)] {
        let osc = Oscillator::new("stand", F_HZ, ZETA, PHASE);
        let sampler = Sampler::new("controller");
        let names = [
            (0, "z"),
            (0, "v"),
            (0, "u_out"),
            (0, "enable"),
            (1, "y"),
            (1, "x"),
        ];
        let vars: Vec<(usize, skytop::master::VarRef)> = names
            .iter()
            .map(|&(i, n)| {
                let v = if i == 0 {
                    osc.lookup(n)
                } else {
                    sampler.lookup(n)
                };
                (i, v.expect("variable"))
            })
            .collect();
        // 0: one watch per slave and type (grouped as an observer might),
        // 1: one watch of all six, 2: read directly.
        let run = |how: u8| {
            let counts = [Arc::new(Mutex::new(0u64)), Arc::new(Mutex::new(0u64))];
            let slaves: Vec<Box<dyn Slave>> = vec![
                Box::new(Counted {
                    inner: Box::new(osc.clone()),
                    real_reads: counts[0].clone(),
                }),
                Box::new(Counted {
                    inner: Box::new(Sampler::new("controller")),
                    real_reads: counts[1].clone(),
                }),
            ];
            let config = MasterConfig {
                start: 0,
                stop: to_ticks(0.5),
                max_step: to_ticks(1e-3),
                event: tolerance.map(|tolerance| EventLocation {
                    var: vars[0].1,
                    tolerance,
                }),
                coupling: Coupling::GaussSeidel,
            };
            let connections = vec![Connection {
                from: vars[0],
                to: vars[5],
            }];
            let mut master = Master::new(slaves, connections, vec![], config).expect("master");
            let mut rows = if how == 0 {
                let groups = [(0, vec![0, 1, 2]), (0, vec![3]), (1, vec![4, 5])];
                let watches = groups
                    .iter()
                    .map(|(i, ks)| {
                        let vrs: Vec<u32> = ks.iter().map(|&k| vars[k].1.vr).collect();
                        let w = master.watch(*i, vars[ks[0]].1.ty, &vrs).expect("watch");
                        (w, ks.len())
                    })
                    .collect();
                Rows::Watched(watches, Vec::new())
            } else if how == 1 {
                let w = master.watch_vars(&vars).expect("watch");
                Rows::Watched(vec![(w, vars.len())], Vec::new())
            } else {
                Rows::Direct(vars.clone(), Vec::new())
            };
            master.initialize(&[]).expect("init");
            let stats = master.run(&mut rows, &mut |_| {}).expect("run");
            let rows = match rows {
                Rows::Watched(_, r) | Rows::Direct(_, r) => r,
            };
            let reads = counts.map(|c| *c.lock().expect("lock"));
            (stats, rows, reads)
        };
        let (stats, watched, reads) = run(0);
        let (_, one_watch, one_watch_reads) = run(1);
        let (_, direct, _) = run(2);
        assert_eq!(one_watch_reads, reads, "{tolerance:?}");
        for rows in [&watched, &one_watch] {
            assert_eq!(rows.len(), direct.len());
            for (k, (a, b)) in rows.iter().zip(&direct).enumerate() {
                let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(a), bits(b), "{tolerance:?}, point {k}: {a:?} vs {b:?}");
            }
        }
        if tolerance.is_none() {
            // One Real read of each slave per step (the oscillator's for
            // the connection, which the observer's z, v and u_out share;
            // the sampler's for the observer), and those of
            // initialization: the oscillator's outputs copied before and
            // after its exit, the sampler's first observation.
            assert_eq!(reads, [stats.steps + 2, stats.steps + 1], "{stats:?}");
        } else {
            assert!(stats.crossings > 5 && stats.rejected_steps > 0, "{stats:?}");
        }
    }
}
