"""A coupled skytop scenario under fmpy or libcosim, at a fixed step.

Usage: python cosim.py SPEC.json

SPEC (written by the skytop runner from a scenario):
  {"tool": "fmpy" | "libcosim",
   "instances": [{"name": ..., "fmu": PATH, "parameters": {VAR: value}}],
   "connections": [[FROM_INST, FROM_VAR, TO_INST, TO_VAR]],
   "actions": [{"at": SECONDS, "instance": ..., "variable": ..., "value": v}],
   "step": SECONDS, "stop": SECONDS,
   "record": [[INST, VAR]],          # Real outputs, written every step
   "csv": PATH or null}

Both loops are Jacobi: every instance steps from t, then the outputs at
t + h are copied to the inputs (libcosim's fixed-step algorithm; the fmpy
loop does the same so the two are comparable). A `set` action due at t is
applied before the step from t. Prints one JSON line:
{"tool", "wall_s" (the stepping loop only, not loading), "steps"}.
"""

import json
import math
import sys
import time


def load_spec(path):
    with open(path) as f:
        return json.load(f)


def steps_of(spec):
    n = spec["stop"] / spec["step"]
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise SystemExit(f"stop {spec['stop']} is not a multiple of the step {spec['step']}")
    return int(round(n))


def write_csv(path, names, rows):
    with open(path, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")


def run_fmpy(spec):
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    h, n = spec["step"], steps_of(spec)
    units = {}
    for inst in spec["instances"]:
        md = fmpy.read_model_description(inst["fmu"])
        unzip = fmpy.extract(inst["fmu"])
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=inst["name"])
        fmu.instantiate()
        vars_ = {v.name: v for v in md.modelVariables}
        units[inst["name"]] = (fmu, vars_)

    def setter(inst, var, value):
        fmu, vars_ = units[inst]
        v = vars_[var]
        if v.type == "Real":
            fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "Integer":
            fmu.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            raise SystemExit(f"{inst}.{var}: type {v.type} not supported")

    for inst in spec["instances"]:
        fmu, _ = units[inst["name"]]
        for k, val in inst["parameters"].items():
            setter(inst["name"], k, val)
        fmu.setupExperiment(startTime=0.0, stopTime=spec["stop"])
        fmu.enterInitializationMode()
    # Connections are all Real here (the stand/controller loop).
    conns = []
    for fi, fv, ti, tv in spec["connections"]:
        conns.append((units[fi][0], units[fi][1][fv].valueReference,
                      units[ti][0], units[ti][1][tv].valueReference))

    def transfer():
        for f_fmu, f_vr, t_fmu, t_vr in conns:
            t_fmu.setReal([t_vr], f_fmu.getReal([f_vr]))

    transfer()
    for inst in spec["instances"]:
        units[inst["name"]][0].exitInitializationMode()
    transfer()
    rec = [(units[i][0], units[i][1][v].valueReference) for i, v in spec["record"]]
    actions = sorted(spec["actions"], key=lambda a: a["at"])
    fmus = [units[i["name"]][0] for i in spec["instances"]]
    rows = []
    want_rows = bool(spec.get("csv"))
    if want_rows:
        rows.append([0.0] + [f.getReal([vr])[0] for f, vr in rec])
    t0 = time.perf_counter()
    a = 0
    for k in range(n):
        t = k * h
        while a < len(actions) and actions[a]["at"] <= t + 1e-12:
            act = actions[a]
            setter(act["instance"], act["variable"], act["value"])
            a += 1
        for f in fmus:
            f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        transfer()
        if want_rows:
            rows.append([(k + 1) * h] + [f.getReal([vr])[0] for f, vr in rec])
    wall = time.perf_counter() - t0
    for f in fmus:
        f.terminate()
        f.freeInstance()
    if want_rows:
        write_csv(spec["csv"], [f"{i}.{v}" for i, v in spec["record"]], rows)
    return wall, n


def run_libcosim(spec):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimSlave import CosimLocalSlave

    REAL, INTEGER, BOOLEAN = (CosimVariableType.REAL.value, CosimVariableType.INTEGER.value,
                              CosimVariableType.BOOLEAN.value)

    log_output_level(CosimLogLevel.WARNING)
    h, n = spec["step"], steps_of(spec)
    step_ns = int(round(h * 1e9))
    ex = CosimExecution.from_step_size(step_size=step_ns)
    index, refs = {}, {}
    for inst in spec["instances"]:
        slave = CosimLocalSlave(fmu_path=inst["fmu"], instance_name=inst["name"])
        i = ex.add_local_slave(local_slave=slave)
        if i < 0:
            raise SystemExit(f"libcosim could not add {inst['fmu']}")
        index[inst["name"]] = i
        refs[inst["name"]] = {v.name.decode(): (v.reference, int(v.type))
                              for v in ex.slave_variables(slave_index=i)}
    # libcosim variable types (CosimVariableType): REAL, INTEGER, STRING, BOOLEAN.
    def typed(inst, var):
        try:
            return refs[inst][var]
        except KeyError:
            raise SystemExit(f"libcosim: {inst} has no variable {var}")

    for inst in spec["instances"]:
        for k, val in inst["parameters"].items():
            vr, ty = typed(inst["name"], k)
            i = index[inst["name"]]
            if ty == REAL:
                ex.real_initial_value(slave_index=i, variable_reference=vr, value=float(val))
            elif ty == INTEGER:
                ex.integer_initial_value(slave_index=i, variable_reference=vr, value=int(val))
            elif ty == BOOLEAN:
                ex.boolean_initial_value(slave_index=i, variable_reference=vr, value=bool(val))
            else:
                raise SystemExit(f"libcosim: {inst['name']}.{k}: variable type {ty} not supported")
    for fi, fv, ti, tv in spec["connections"]:
        rc = ex.connect_real_variables(output_slave_index=index[fi], output_variable_reference=typed(fi, fv)[0],
                                       input_slave_index=index[ti], input_variable_reference=typed(ti, tv)[0])
        if rc != 0:  # the C status: 0 is success
            raise SystemExit(f"libcosim: cannot connect {fi}.{fv} -> {ti}.{tv}")
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=manip)
    want_rows = bool(spec.get("csv"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    rec = [(index[i], typed(i, v)[0]) for i, v in spec["record"]]
    actions = sorted(spec["actions"], key=lambda a: a["at"])

    def apply(act):
        i = index[act["instance"]]
        vr, ty = typed(act["instance"], act["variable"])
        if ty == REAL:
            manip.slave_real_values(i, [vr], [float(act["value"])])
        elif ty == INTEGER:
            manip.slave_integer_values(i, [vr], [int(act["value"])])
        elif ty == BOOLEAN:
            manip.slave_boolean_values(i, [vr], [bool(act["value"])])
        else:
            raise SystemExit(f"libcosim: {act['instance']}.{act['variable']}: variable type {ty} not supported")

    def sample(t):
        return [t] + [obs.last_real_values(slave_index=i, variable_references=[vr])[0] for i, vr in rec]

    rows = []
    t0 = time.perf_counter()
    if want_rows:
        # One step at a time, sampling the outputs after every step.
        a = 0
        for k in range(n):
            t = k * h
            while a < len(actions) and actions[a]["at"] <= t + 1e-12:
                apply(actions[a])
                a += 1
            if not ex.step():
                raise SystemExit(f"libcosim step from t = {t} failed")
            rows.append(sample((k + 1) * h))
    else:
        # As fast as libcosim goes: simulate_until each action, then the stop.
        done = 0
        for act in actions:
            k_at = int(round(act["at"] / h))
            if k_at > done:
                if not ex.simulate_until(target_time=k_at * step_ns):
                    raise SystemExit("libcosim simulate_until failed")
                done = k_at
            apply(act)
        if not ex.simulate_until(target_time=n * step_ns):
            raise SystemExit("libcosim simulate_until failed")
    wall = time.perf_counter() - t0
    if want_rows:
        write_csv(spec["csv"], [f"{i}.{v}" for i, v in spec["record"]], rows)
    return wall, n


def main():
    spec = load_spec(sys.argv[1])
    tool = spec["tool"]
    if tool == "fmpy":
        wall, n = run_fmpy(spec)
    elif tool == "libcosim":
        wall, n = run_libcosim(spec)
    else:
        raise SystemExit(f"unknown tool {tool}")
    if not math.isfinite(wall):
        raise SystemExit("no wall time")
    print(json.dumps({"tool": tool, "wall_s": wall, "steps": n}))


if __name__ == "__main__":
    main()
