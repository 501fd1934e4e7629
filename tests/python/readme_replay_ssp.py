"""The replay and the SSP through third-party tools, against skytop's runs.

usage: readme_replay_ssp.py FMU_DIR SKYTOP_SSP_RESULTS.csv REPLAY_RESULT_DIR

* fmpy's simulate_ssp on FMU_DIR/StandWithController.ssp, called as the
  README shows it (no parameter set, step_size=1e-3), and libcosim's
  CosimExecution.from_ssp_file on the same SSP, against skytop's run of the
  same system (tests/data/ssp-system.toml), from 4 s on.
* The fmpy command a `--record-for-replay` run stored in its summary.json,
  run as it is in the result directory, against the run's controller.mass
  from the start of its metrics window on.
"""
import json
import os
import shlex
import subprocess
import sys

import numpy as np

# skytop's and the third-party runs of the same system with the same FMUs:
# they differ only by fmpy's zero inputs before the first connection
# update (a transient gone by 4 s), so 0.01 % is wide for them; libcosim
# steps exactly as skytop's Jacobi order and agrees to rounding.
TOL = 1e-4


def fail(msg):
    print(f"FAIL {msg}")
    sys.exit(1)


def check_ssp(ssp, skytop_csv):
    from fmpy.ssp.simulation import simulate_ssp
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from ssp_libcosim import sample_ssp

    log_output_level(CosimLogLevel.WARNING)
    d = np.genfromtxt(skytop_csv, delimiter=",", names=True)
    sky_t, sky_m = d["time"], d["controllermass"]
    stop = float(sky_t[-1])

    r = simulate_ssp(ssp, stop_time=stop, step_size=1e-3)
    # fmpy's row at t holds the values after its step from t.
    t = r["time"] + 1e-3
    w = (t >= 4.0) & (t <= stop)
    ref = np.interp(t[w], sky_t, sky_m)
    err = float(np.max(np.abs(r["controller.mass"][w] / ref - 1.0)))
    truth = float(np.max(np.abs(r["controller.mass"][w] / r["stand.mass"][w] - 1.0)))
    print(f"ok   fmpy simulate_ssp vs skytop: max |mass ratio - 1| {100 * err:.2e} % over 4-{stop:g} s "
          f"(estimate vs true mass {100 * truth:.4f} %)")
    if not err < TOL:
        fail(f"fmpy simulate_ssp differs from skytop by {100 * err:.4f} %")

    worst = 0.0
    samples = 0
    try:
        for tt, (m,) in sample_ssp(ssp, np.arange(4.0, stop + 1e-9, 0.25), ["controller.mass"]):
            k = int(np.argmin(np.abs(sky_t - tt)))
            if abs(sky_t[k] - tt) > 1e-9:
                fail(f"skytop has no sample at {tt} s")
            worst = max(worst, abs(m / sky_m[k] - 1.0))
            samples += 1
    except RuntimeError as e:
        fail(str(e))
    print(f"ok   libcosim SSP vs skytop: max |mass ratio - 1| {100 * worst:.2e} % at {samples} samples over 4-{stop:g} s")
    if not worst < TOL:
        fail(f"libcosim differs from skytop by {100 * worst:.4f} %")


def check_replay(result_dir):
    summary = json.load(open(os.path.join(result_dir, "summary.json")))
    cmd = summary["replay"]["fmpy_command"]
    w0 = summary["metrics"]["window"][0]
    args = shlex.split(cmd)
    assert args[0] == "fmpy"
    out_csv = os.path.join(result_dir, "fmpy-replay.csv")
    fmpy = os.path.join(os.path.dirname(sys.executable), "fmpy")
    p = subprocess.run([fmpy] + args[1:] + ["--output-file", out_csv], cwd=result_dir,
                       capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"{cmd}: exit {p.returncode}: {p.stderr}")
    r = np.genfromtxt(out_csv, delimiter=",", names=True)
    d = np.genfromtxt(os.path.join(result_dir, "results.csv"), delimiter=",", names=True)
    if len(r) != len(d) or np.max(np.abs(r["time"] - d["time"])) > 1e-9:
        fail(f"fmpy replay has {len(r)} rows, the run {len(d)}, or other times")
    w = d["time"] >= w0
    err = float(np.max(np.abs(r["mass"][w] / d["controllermass"][w] - 1.0)))
    before = float(np.max(np.abs(r["mass"][~w] - d["controllermass"][~w])))
    print(f"ok   fmpy replay ({cmd}): max |mass ratio - 1| {100 * err:.2e} % from the metrics window start {w0} s "
          f"(max |difference| before it {before:.3g} kg: fmpy initializes with the first row)")
    if not err < TOL:
        fail(f"fmpy replay differs from the run by {100 * err:.4f} %")


def main():
    fmu_dir, skytop_csv, replay_dir = sys.argv[1:4]
    check_ssp(os.path.join(fmu_dir, "StandWithController.ssp"), skytop_csv)
    check_replay(replay_dir)
    print("replay and SSP checks passed")


if __name__ == "__main__":
    main()
