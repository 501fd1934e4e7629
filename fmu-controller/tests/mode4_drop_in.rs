//! Mode 4 dropped into a stand that is not ThrustStand: a 2-DOF stand
//! written here, with other masses and arms, a static coupling that
//! changes sign during the burn, the drive force applied off the c.g.,
//! 30-50 Hz, sensor noise. MassController is given only K, the sensor
//! arms and the frequency range.

use fmi2::{Model, Values};
use fmu_controller::{MassController, Var};
use std::f64::consts::PI;

/// The stand: heave Z and pitch ψ,
///   M Z'' + C Z' + Kc ψ + Cc ψ' + K Z = F,
///   J ψ'' + Cψ ψ' + Kc Z + Cc Z' + Kψ ψ = d F,
/// with every coefficient but K linear in the burn (mass 200 → 110 kg over
/// 20 s from t = 2 s), F = F0 sin θ + the probe, the shaker's frequency
/// following its command with a 5 ms lag.
struct Stand {
    x: [f64; 6], // Z, Z', ψ, ψ', θ, ω
    t: f64,
    noise: f64,
    rng: u64,
}

const K: f64 = 1.0e7;
const L_FRONT: f64 = 0.30;
const L_REAR: f64 = 0.55;
/// Drive force arm off the c.g. [m].
const D_FORCE: f64 = 0.08;
const F0: f64 = 400.0;
const T_IGN: f64 = 2.0;
const T_BURN: f64 = 20.0;

struct Coef {
    m: f64,
    c: f64,
    j: f64,
    cp: f64,
    kp: f64,
    kc: f64,
    cc: f64,
}

fn coef(t: f64) -> Coef {
    let s = ((t - T_IGN) / T_BURN).clamp(0.0, 1.0);
    let lin = |a: f64, b: f64| a + (b - a) * s;
    let m = lin(200.0, 110.0);
    Coef {
        m,
        c: 2.0 * lin(0.006, 0.012) * (K * m).sqrt(),
        j: lin(9.0, 6.0),
        cp: lin(40.0, 60.0),
        // Pitch mode ≈ 38 Hz at ignition, ≈ 47 Hz at burnout: it crosses
        // the heave mode (35.6 → 48 Hz) in the burn.
        kp: 5.2e5,
        // The static coupling changes sign at mid-burn.
        kc: lin(6.0e5, -6.0e5),
        cc: lin(-30.0, 30.0),
    }
}

impl Stand {
    fn new(noise: f64, w0: f64) -> Self {
        Stand {
            x: [0.0, 0.0, 0.0, 0.0, 0.0, w0],
            t: 0.0,
            noise,
            rng: 0x2545_F491_4F6C_DD1D,
        }
    }

    fn force(&self, probe: f64) -> f64 {
        F0 * self.x[4].sin() + probe
    }

    fn rhs(&self, t: f64, x: &[f64; 6], w_cmd: f64, probe: f64) -> [f64; 6] {
        let c = coef(t);
        let f = F0 * x[4].sin() + probe;
        let za = (f - K * x[0] - c.c * x[1] - c.kc * x[2] - c.cc * x[3]) / c.m;
        let pa = (D_FORCE * f - c.kp * x[2] - c.cp * x[3] - c.kc * x[0] - c.cc * x[1]) / c.j;
        [x[1], za, x[3], pa, x[5], (w_cmd - x[5]) / 0.005]
    }

    /// Advances by `h` in ten RK4 steps with the inputs held.
    fn step(&mut self, h: f64, w_cmd: f64, probe: f64) {
        let n = 10;
        let dt = h / n as f64;
        for _ in 0..n {
            let x = self.x;
            let add = |a: &[f64; 6], k: &[f64; 6], s: f64| std::array::from_fn(|i| a[i] + s * k[i]);
            let k1 = self.rhs(self.t, &x, w_cmd, probe);
            let k2 = self.rhs(self.t + dt / 2.0, &add(&x, &k1, dt / 2.0), w_cmd, probe);
            let k3 = self.rhs(self.t + dt / 2.0, &add(&x, &k2, dt / 2.0), w_cmd, probe);
            let k4 = self.rhs(self.t + dt, &add(&x, &k3, dt), w_cmd, probe);
            self.x = std::array::from_fn(|i| {
                x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            self.t += dt;
        }
    }

    fn gauss(&mut self) -> f64 {
        let mut u = || {
            self.rng ^= self.rng << 13;
            self.rng ^= self.rng >> 7;
            self.rng ^= self.rng << 17;
            ((self.rng >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    }

    /// (z_front, z_rear) with sensor noise.
    fn sensors(&mut self) -> (f64, f64) {
        let (z, p) = (self.x[0], self.x[2]);
        let nf = self.noise * self.gauss();
        let nr = self.noise * self.gauss();
        (z - L_FRONT * p + nf, z + L_REAR * p + nr)
    }
}

/// Runs the drop-in firing; returns (max, RMS) relative mass error from 2 s
/// after ignition to burnout and the largest |z_front| before ignition.
fn firing(mode: i32, noise: f64, h: f64) -> (f64, f64, f64) {
    let w0 = 2.0 * PI * 35.0;
    let mut stand = Stand::new(noise, w0);
    let mut v = Values::from_table(Var::VARIABLES);
    v.set_integer(Var::Mode, mode);
    v.set_real(Var::K, K);
    v.set_real(Var::LFront, L_FRONT);
    v.set_real(Var::LRear, L_REAR);
    v.set_real(Var::FMin, 30.0);
    v.set_real(Var::FMax, 50.0);
    v.set_real(Var::FStart, 35.0);
    v.set_boolean(Var::Enable, false);
    let mut probe = 0.0;
    let inputs = |stand: &mut Stand, v: &mut Values, probe: f64| {
        let (zf, zr) = stand.sensors();
        v.set_real(Var::ZFront, zf);
        v.set_real(Var::ZRear, zr);
        v.set_real(Var::ZSensor, zf + zr);
        v.set_real(Var::ForceSin, stand.x[4].sin());
        v.set_real(Var::ForceCos, stand.x[4].cos());
        v.set_real(Var::DriveSpeed, stand.x[5]);
        v.set_real(Var::Force, stand.force(probe));
    };
    inputs(&mut stand, &mut v, probe);
    let mut c = MassController::new(&v);
    c.initialize(&mut v, 0.0).expect("initialize");
    let n = ((T_IGN + T_BURN + 1.0) / h).round() as usize;
    let (mut max, mut sum, mut cnt, mut amp) = (0.0f64, 0.0, 0usize, 0.0f64);
    for k in 0..n {
        let t = k as f64 * h;
        stand.step(h, v.real(Var::DriveFrequency), probe);
        inputs(&mut stand, &mut v, probe);
        v.set_boolean(Var::Enable, t >= 0.5);
        c.do_step(&mut v, t, h).expect("do_step");
        probe = v.real(Var::ProbeForce);
        let t1 = t + h;
        if t1 < T_IGN && t1 > 0.5 {
            amp = amp.max(stand.x[0].abs());
        }
        if (T_IGN + 2.0..=T_IGN + T_BURN).contains(&t1) {
            let e = v.real(Var::Mass) / coef(t1).m - 1.0;
            max = max.max(e.abs());
            sum += e * e;
            cnt += 1;
        }
    }
    (max, (sum / cnt as f64).sqrt(), amp)
}

#[test]
fn mode4_on_another_coupled_stand() {
    let (_, _, amp) = firing(4, 0.0, 1e-3);
    let noise = 0.003 * amp;
    // The stand is coupled: mode 3's lock point is off its mass.
    let (lock, _, _) = firing(3, noise, 1e-3);
    println!(
        "drop-in stand, mode 3 (phase lock on z_sensor): max {:.2} %",
        100.0 * lock
    );
    assert!(
        lock > 0.01,
        "the test's stand is not coupled enough to tell"
    );
    for (name, n) in [("no noise", 0.0), ("noise 0.3 %", noise)] {
        let (max, rms, _) = firing(4, n, 1e-3);
        println!(
            "drop-in 2-DOF stand (200 -> 110 kg, 30-50 Hz, coupling +6e5 -> -6e5 N, force {D_FORCE} m off the c.g.), {name}: \
             max {:.4} %, RMS {:.4} % (target max 0.5 %)",
            100.0 * max,
            100.0 * rms
        );
        assert!(max < 5e-3, "{name}: max {max:.2e}");
    }
}
