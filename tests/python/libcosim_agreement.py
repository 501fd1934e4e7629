"""A coupled skytop scenario under libcosim's fixed-step algorithm, recorded
at every communication point, for comparison with the skytop runner.

Usage: python libcosim_agreement.py SPEC.json OUT.csv

SPEC (written by tests/libcosim_agreement.rs from a scenario):
  {"instances": [{"name": ..., "fmu": PATH, "parameters": {VAR: value}}],
   "connections": [[FROM_INST, FROM_VAR, TO_INST, TO_VAR]],
   "actions": [{"at": SECONDS, "instance": ..., "variable": ..., "value": v}],
   "step": SECONDS, "stop": SECONDS,
   "record": [[INST, VAR]]}            # Real variables

OUT.csv: `time` (libcosim's own time points, ns / 1e9) and one column per
recorded variable, one row per step (t = h, 2h, ..., stop).

What this relies on in libcosim (its fixed_step_algorithm and time.hpp, as
bundled by libcosimpy 0.0.6; the bit-identical results confirm each point):
* Parameters are `*_initial_value`s: start values, set in the instantiated
  state, before fmi2SetupExperiment / fmi2EnterInitializationMode.
* Initialization: N rounds (N = number of slaves) of "set inputs, read
  outputs" in initialization mode, each followed by a transfer of every
  connection; then fmi2ExitInitializationMode for every slave and one more
  transfer, so the first step sees the outputs after initialization.
* The fixed-step algorithm steps every slave from t to t + h with the
  inputs it was given, then transfers every connection (outputs at t + h
  become inputs of the step from t + h): Jacobi coupling.
* An override (CosimManipulator.create_override) set between two calls of
  simulate_until acts on the slave's input from its next step on, and
  holds (a `set` action at that time).
* Time is integer nanoseconds; fmi2DoStep gets t = ns / 1e9 (one rounding)
  and h = t(k+1) - t(k) computed in doubles.
"""

import csv
import json
import sys

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

# libcosim variable types as returned by slave_variables() (3 is Boolean,
# 2 String: not the order of the FMI type elements).
REAL = CosimVariableType.REAL.value
INTEGER = CosimVariableType.INTEGER.value
BOOLEAN = CosimVariableType.BOOLEAN.value


def fail(what):
    raise SystemExit(f"libcosim: {what}")


def main():
    log_output_level(CosimLogLevel.WARNING)
    with open(sys.argv[1]) as f:
        spec = json.load(f)
    out_csv = sys.argv[2]
    step_ns = int(round(spec["step"] * 1e9))
    stop_ns = int(round(spec["stop"] * 1e9))
    if stop_ns % step_ns:
        fail(f"stop {spec['stop']} s is not a multiple of the step {spec['step']} s")
    n_steps = stop_ns // step_ns

    ex = CosimExecution.from_step_size(step_size=step_ns)
    index, refs = {}, {}
    for inst in spec["instances"]:
        slave = CosimLocalSlave(fmu_path=inst["fmu"], instance_name=inst["name"])
        i = ex.add_local_slave(local_slave=slave)
        if i < 0:
            fail(f"could not add {inst['fmu']}")
        index[inst["name"]] = i
        refs[inst["name"]] = {
            v.name.decode(): (v.reference, int(v.type)) for v in ex.slave_variables(slave_index=i)
        }

    def var(inst, name):
        try:
            return refs[inst][name]
        except KeyError:
            fail(f"{inst} has no variable {name}")

    for inst in spec["instances"]:
        i = index[inst["name"]]
        for name, value in inst["parameters"].items():
            vr, ty = var(inst["name"], name)
            if ty == REAL:
                ok = ex.real_initial_value(slave_index=i, variable_reference=vr, value=float(value))
            elif ty == INTEGER:
                ok = ex.integer_initial_value(slave_index=i, variable_reference=vr, value=int(value))
            elif ty == BOOLEAN:
                ok = ex.boolean_initial_value(slave_index=i, variable_reference=vr, value=bool(value))
            else:
                fail(f"{inst['name']}.{name}: unsupported type {ty}")
            if not ok:
                fail(f"cannot set the initial value {inst['name']}.{name} = {value}")

    for fi, fv, ti, tv in spec["connections"]:
        (fvr, fty), (tvr, tty) = var(fi, fv), var(ti, tv)
        if fty != tty:
            fail(f"{fi}.{fv} -> {ti}.{tv}: types differ")
        connect = {REAL: ex.connect_real_variables, INTEGER: ex.connect_integer_variables,
                   BOOLEAN: ex.connect_boolean_variables}[fty]
        rc = connect(output_slave_index=index[fi], output_variable_reference=fvr,
                     input_slave_index=index[ti], input_variable_reference=tvr)
        if rc != 0:  # the C status: 0 is success
            fail(f"cannot connect {fi}.{fv} -> {ti}.{tv}")

    manipulator = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=manipulator)
    # A buffer for every step (libcosim's default keeps 10,000 samples).
    observer = CosimObserver.create_time_series(buffer_size=n_steps + 1)
    ex.add_observer(observer=observer)
    recorded = []
    for inst, name in spec["record"]:
        vr, ty = var(inst, name)
        if ty != REAL:
            fail(f"{inst}.{name}: only Real variables are recorded")
        if not observer.start_time_series(index[inst], vr, CosimVariableType.REAL):
            fail(f"cannot observe {inst}.{name}")
        recorded.append((index[inst], vr))

    def override(act):
        i = index[act["instance"]]
        vr, ty = var(act["instance"], act["variable"])
        if ty == REAL:
            ok = manipulator.slave_real_values(i, [vr], [float(act["value"])])
        elif ty == INTEGER:
            ok = manipulator.slave_integer_values(i, [vr], [int(act["value"])])
        else:
            ok = manipulator.slave_boolean_values(i, [vr], [bool(act["value"])])
        if not ok:
            fail(f"cannot override {act['instance']}.{act['variable']}")

    # Simulate in pieces: up to each action's time, apply it, go on.
    done_ns = 0
    for act in sorted(spec["actions"], key=lambda a: a["at"]):
        at_ns = int(round(act["at"] * 1e9))
        if at_ns % step_ns:
            fail(f"action at {act['at']} s is not on the step grid")
        if at_ns > done_ns:
            if not ex.simulate_until(target_time=at_ns):
                fail(f"simulate_until {at_ns} ns failed")
            done_ns = at_ns
        override(act)
    if not ex.simulate_until(target_time=stop_ns):
        fail(f"simulate_until {stop_ns} ns failed")

    # Samples of steps 1..N (the observer also keeps the initial one, step 0).
    times, columns = None, []
    for i, vr in recorded:
        t, steps, values = observer.time_series_real_samples(i, vr, from_step=1, sample_count=n_steps)
        if len(values) != n_steps or list(steps) != list(range(1, n_steps + 1)):
            fail(f"slave {i} vr {vr}: {len(values)} samples, expected {n_steps}")
        if times is None:
            times = t
        columns.append(values)
    with open(out_csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + [f"{i}.{v}" for i, v in spec["record"]])
        for k in range(n_steps):
            w.writerow([repr(times[k] / 1e9)] + [repr(float(c[k])) for c in columns])
    print(json.dumps({"steps": n_steps, "stop_ns": stop_ns}))


if __name__ == "__main__":
    main()
