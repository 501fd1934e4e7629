"""Third-party FMI tools against the packaged skytop FMUs.

Usage: python third_party.py FMU_DIR

Checks, for every FMU in FMU_DIR: `fmpy validate` finds no problems,
`fmutool -check` (fmu-manipulation-toolbox) reports no error, libcosim
(libcosimpy) loads, initializes and steps it. For ThrustStand it also runs
the default experiment under `fmpy simulate` and checks that the open-loop
run is the one the defaults promise: the shaker at the live-motor frequency
builds up a resonance. Exits non-zero on the first failed check, with a
message naming the FMU and the check.
"""

import math
import os
import subprocess
import sys

import fmpy
import fmpy.validation
import numpy as np

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave


def fail(fmu, what):
    print(f"FAIL {os.path.basename(fmu)}: {what}")
    sys.exit(1)


def check_fmpy_validate(fmu):
    problems = fmpy.validation.validate_fmu(fmu)
    if problems:
        fail(fmu, "fmpy validate: " + "; ".join(str(p) for p in problems))
    print(f"ok   fmpy validate {os.path.basename(fmu)}: no problems")


def check_fmutool(fmu):
    exe = os.path.join(os.path.dirname(sys.executable), "fmutool")
    out = subprocess.run([exe, "-input", fmu, "-check"], capture_output=True, text=True)
    text = out.stdout + out.stderr
    if out.returncode != 0 or "ERROR" in text or "No semantic error" not in text:
        fail(fmu, "fmutool -check:\n" + text)
    print(f"ok   fmutool -check {os.path.basename(fmu)}: compliant, no semantic error")


def real_outputs(fmu):
    """The Real outputs of the FMU's model description (for FMUs without a
    chosen list)."""
    md = fmpy.read_model_description(fmu)
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


def check_libcosim(fmu, outputs, seconds=1.0):
    step_ns = 1_000_000
    execution = CosimExecution.from_step_size(step_size=step_ns)
    slave = CosimLocalSlave(fmu_path=os.path.abspath(fmu), instance_name="unit")
    index = execution.add_local_slave(local_slave=slave)
    if index < 0:
        fail(fmu, "libcosim could not add the slave")
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(slave_index=index)}
    missing = [name for name in outputs if name not in refs]
    if missing:
        fail(fmu, f"libcosim does not see the outputs {missing}")
    if not execution.simulate_until(target_time=int(seconds * 1e9)):
        fail(fmu, "libcosim simulate_until failed")
    values = observer.last_real_values(slave_index=index, variable_references=[refs[n] for n in outputs])
    if not all(math.isfinite(v) for v in values):
        fail(fmu, f"libcosim outputs not finite: {dict(zip(outputs, values))}")
    print(f"ok   libcosim {os.path.basename(fmu)}: {seconds} s in 1 ms steps, "
          + ", ".join(f"{n}={v:.6g}" for n, v in zip(outputs, values)))
    return dict(zip(outputs, values))


def check_stand_default_experiment(fmu):
    result = fmpy.simulate_fmu(fmu, output=["z_sensor", "mass", "omega_n", "drive_speed"], output_interval=1e-3)
    t = result["time"]
    z = result["z_sensor"]
    md = fmpy.read_model_description(fmu)
    start = {v.name: v.start for v in md.modelVariables}
    t_ign = float(start["t_ignition"])
    early = np.max(np.abs(z[t <= 0.05]))
    built = np.max(np.abs(z[(t > t_ign - 0.5) & (t <= t_ign)]))
    if not built > 10 * early:
        fail(fmu, f"fmpy simulate: no resonance build-up (|z| {early:.3g} in the first 50 ms, {built:.3g} before ignition)")
    # Before ignition the drive sits on the live-motor natural frequency.
    pre = t < t_ign
    wn = result["omega_n"][pre]
    if not np.allclose(result["drive_speed"][pre][-1], wn[-1], rtol=1e-3):
        fail(fmu, "fmpy simulate: the default drive is not at the live-motor natural frequency")
    print(f"ok   fmpy simulate ThrustStand defaults: |z_sensor| {early:.3g} m -> {built:.3g} m before ignition at {t_ign} s, "
          f"fn {wn[-1] / (2 * math.pi):.3f} Hz")


def check_ssp(ssp):
    """The coupled operational system (stand with shaker, controller mode 3)
    in fmpy's SSP simulation and in libcosim: locked onto the burning
    motor, mass within 0.1 % from 2 s after ignition."""
    from fmpy.ssp.simulation import simulate_ssp
    from ssp_libcosim import sample_ssp

    stop = 12.0
    # As the README shows it: no parameter set (fmpy ignores the SSD's
    # bindings; they equal the FMUs' defaults), a 1 ms step.
    r = simulate_ssp(ssp, stop_time=stop, step_size=1e-3)
    window = r["time"] >= 4.0
    err = np.max(np.abs(r["controller.mass"][window] / r["stand.mass"][window] - 1.0))
    if not err < 1e-3:
        fail(ssp, f"fmpy simulate_ssp: mass error {100 * err:.4f} % over 4-{stop} s")
    print(f"ok   fmpy simulate_ssp {os.path.basename(ssp)}: mass error {100 * err:.4f} % over 4-{stop} s")

    worst = 0.0
    try:
        for _, (est, true) in sample_ssp(ssp, np.arange(4.0, stop + 1e-9, 0.5),
                                         ["controller.mass", "stand.mass"]):
            worst = max(worst, abs(est / true - 1.0))
    except RuntimeError as e:
        fail(ssp, str(e))
    if not worst < 1e-3:
        fail(ssp, f"libcosim SSP: mass error {100 * worst:.4f} % over 4-{stop} s")
    print(f"ok   libcosim SSP {os.path.basename(ssp)}: mass error {100 * worst:.4f} % at 0.5 s samples over 4-{stop} s")

def main():
    log_output_level(CosimLogLevel.WARNING)
    fmu_dir = sys.argv[1]
    fmus = sorted(os.path.join(fmu_dir, f) for f in os.listdir(fmu_dir) if f.endswith(".fmu"))
    if not fmus:
        print(f"FAIL no .fmu files in {fmu_dir}")
        sys.exit(1)
    outputs = {
        "ThrustStand.fmu": ["z_sensor", "mass", "omega_n", "force"],
        "MassController.fmu": ["drive_frequency", "drive_current", "mass", "frequency"],
    }
    for fmu in fmus:
        check_fmpy_validate(fmu)
        check_fmutool(fmu)
        check_libcosim(fmu, outputs.get(os.path.basename(fmu)) or real_outputs(fmu))
        if os.path.basename(fmu) == "ThrustStand.fmu":
            check_stand_default_experiment(fmu)
    for ssp in sorted(os.path.join(fmu_dir, f) for f in os.listdir(fmu_dir) if f.endswith(".ssp")):
        check_ssp(ssp)
    print(f"{len(fmus)} FMUs passed the third-party checks")


if __name__ == "__main__":
    main()
