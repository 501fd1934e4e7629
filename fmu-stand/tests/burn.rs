//! Burn profiles (linear, tabulated, the progressive and regressive
//! presets) and the irregular-burning chunk: the mass output follows the
//! profile, the A10 coefficients follow the mass, and the ground truth stays
//! exact when the chunk and the mass step compose.

mod common;
use common::*;
use fmi2::Values;
use fmu_stand::dynamics::coefficients;
use fmu_stand::mass::{burn, burned_fraction};
use fmu_stand::params::{BurnProfile, Dof, BURN_TABLE_PROGRESSIVE, BURN_TABLE_REGRESSIVE};
use fmu_stand::{StandParams, Var};

/// 2-DOF stand on the shaker, burning from 0.1 s to 1.1 s.
fn short_burn(v: &mut Values) {
    v.set_integer(Var::Dof_, 2);
    v.set_real(Var::TIgnition, 0.1);
    v.set_real(Var::TBurn, 1.0);
}

/// (time, mass, omega_n, z) every communication step of 1 ms up to 1.2 s;
/// the time is the stand's own (its internal grid).
fn record(setup: impl FnOnce(&mut Values)) -> Vec<[f64; 4]> {
    let mut sim = Sim::new(setup);
    let mut out = Vec::new();
    sim.run(1e-3, 1200, |s| {
        out.push([
            s.model.stand().time(),
            s.real(Var::Mass),
            s.real(Var::OmegaN),
            s.real(Var::Z),
        ])
    });
    out
}

/// The same stand as [`short_burn`] as plain parameters.
fn short_burn_params(profile: BurnProfile) -> StandParams {
    let mut p = StandParams::DEFAULT;
    p.dof = Dof::Two;
    p.t_ignition = 0.1;
    p.t_burn = 1.0;
    p.burn_profile = profile;
    p
}

/// Largest deviation over the burn of each burning coefficient's own
/// fraction (value − live)/(burnout − live) from the burned-mass fraction
/// (mass_live − M)/(mass_live − mass_burnout).
fn coefficient_deviation(p: &StandParams) -> f64 {
    let t2 = &p.two_dof;
    let mut worst = 0.0f64;
    for k in 0..=2400 {
        let t = p.t_ignition - 0.1 + k as f64 * 5e-4;
        let c = coefficients(p, t);
        let b = (p.mass_live - c.mass) / (p.mass_live - p.mass_burnout);
        for (value, coef) in [
            (c.inertia, t2.inertia_pitch),
            (c.c, t2.cf_plus_cr),
            (c.c_pitch, t2.lf2cf_plus_lr2cr),
            (c.k_coupling, t2.lrkr_minus_lfkf),
            (c.c_coupling, t2.lrcr_minus_lfcf),
        ] {
            let own = (value - coef.live) / (coef.burnout - coef.live);
            worst = worst.max((own - b).abs());
        }
    }
    worst
}

#[test]
fn linear_table_reproduces_the_linear_profile() {
    // burn_table_1..9 start at 0.9 … 0.1, the linear profile's points.
    let linear = record(short_burn);
    let table = record(|v| {
        short_burn(v);
        v.set_integer(Var::BurnProfile_, 1);
    });
    let (mut dm, mut dz) = (0.0f64, 0.0f64);
    let zmax = linear.iter().map(|r| r[3].abs()).fold(0.0, f64::max);
    for (a, b) in linear.iter().zip(&table) {
        dm = dm.max((a[1] - b[1]).abs() / a[1]);
        dz = dz.max((a[3] - b[3]).abs() / zmax);
    }
    let db = (0..=2000)
        .map(|k| {
            let t = 0.1 + k as f64 * 5e-4;
            let lin = short_burn_params(BurnProfile::Linear);
            let tab =
                short_burn_params(BurnProfile::Tabulated(fmu_stand::params::BURN_TABLE_LINEAR));
            (burned_fraction(&lin, t) - burned_fraction(&tab, t)).abs()
        })
        .fold(0.0, f64::max);
    println!(
        "linear table vs linear profile: burned fraction {db:.2e}, mass {dm:.2e} relative, \
         z {dz:.2e} of its peak"
    );
    // The table's decimals 0.9 … 0.1 are doubles within 1 ulp (1.1e-16) of
    // the linear values, the cubic through collinear points is the line: the
    // burned fraction agrees to a few ulps of 1, the mass (= M_live + ΔM·b,
    // ΔM/M < 1.5) to a few ulps of itself.
    assert!(db <= 1e-15);
    assert!(dm <= 2e-15);
    // Coefficient differences of ~1e-16 relative propagate through 1.2 s of
    // near-resonant response: still far below any modelling effect.
    assert!(dz <= 1e-12);
}

#[test]
fn presets_are_monotone_and_the_mass_follows_the_table() {
    for (code, table, name) in [
        (2, BURN_TABLE_PROGRESSIVE, "progressive"),
        (3, BURN_TABLE_REGRESSIVE, "regressive"),
    ] {
        let rec = record(|v| {
            short_burn(v);
            v.set_integer(Var::BurnProfile_, code);
        });
        let p = StandParams::DEFAULT;
        let (ml, mb) = (p.mass_live, p.mass_burnout);
        // Monotone non-increasing mass, from mass_live to mass_burnout.
        assert!(rec.windows(2).all(|w| w[1][1] <= w[0][1]), "{name}");
        assert_eq!(rec[50][1], ml);
        assert_eq!(rec.last().unwrap()[1], mb);
        // At 10 % … 90 % of t_burn (t = 0.2 … 1.0 s, every 100th ms):
        // M = mass_burnout + (mass_live − mass_burnout)·table.
        let mut worst = 0.0f64;
        for (i, r) in table.iter().enumerate() {
            let row = &rec[100 * (i + 2) - 1];
            assert!((row[0] - 0.1 * (i + 2) as f64).abs() < 1e-12);
            let expected = mb + (ml - mb) * r;
            worst = worst.max((row[1] - expected).abs() / expected);
        }
        // The mean burn rate over the first and the last tenth of the burn.
        let first = (ml - rec[199][1]) / 0.1;
        let last = (rec[999][1] - mb) / 0.1;
        println!(
            "{name}: mass at the table points within {worst:.2e} relative; mean burn rate \
             first tenth {first:.0} kg/s, last tenth {last:.0} kg/s"
        );
        // The sample times are 0.1·k to an ulp: τ within ~1e-16, |dr/dτ| ≤ 1.5.
        assert!(worst <= 1e-13);
        if code == 2 {
            assert!(last > 2.0 * first);
        } else {
            assert!(first > 2.0 * last);
        }
        // Ground truth: omega_n = sqrt(K/mass) of the same mass, exactly.
        assert!(rec.iter().all(|r| r[2] == (p.k / r[1]).sqrt()));
    }
    for table in [BURN_TABLE_PROGRESSIVE, BURN_TABLE_REGRESSIVE] {
        let p = short_burn_params(BurnProfile::Tabulated(table));
        let d = coefficient_deviation(&p);
        println!("coefficients vs burned-mass fraction: {d:.2e}");
        // (value − live)/(burnout − live) and (M_l − M)/(M_l − M_b) are each
        // one subtraction and one division of the same b: a few ulps.
        assert!(d <= 1e-13);
    }
}

#[test]
fn custom_table_with_a_flat_segment() {
    // Burning stops between 30 % and 50 % of t_burn (table 0.7, 0.7, 0.7).
    let rec = record(|v| {
        short_burn(v);
        v.set_integer(Var::BurnProfile_, 1);
        v.set_real(Var::BurnTable4, 0.7);
        v.set_real(Var::BurnTable5, 0.7);
    });
    let p = StandParams::DEFAULT;
    let m07 = p.mass_burnout + 0.7 * (p.mass_live - p.mass_burnout);
    // PCHIP gives zero slope where the data are flat: constant mass there.
    let flat = &rec[399..=599];
    let spread = flat
        .iter()
        .map(|r| (r[1] - m07).abs() / m07)
        .fold(0.0, f64::max);
    println!("flat segment 0.4-0.6 s: mass within {spread:.2e} of 0.7 propellant");
    assert!(spread <= 1e-14);
    assert!(rec.windows(2).all(|w| w[1][1] <= w[0][1]));
}

/// A chunk of 1 % of the propellant at 0.5 s over 50 ms.
fn chunk(v: &mut Values) {
    short_burn(v);
    v.set_real(Var::ChunkFraction, 0.01);
    v.set_real(Var::ChunkTime, 0.5);
    v.set_real(Var::ChunkDuration, 0.05);
}

#[test]
fn chunk_drops_the_mass_by_its_fraction_over_its_duration() {
    for profile in [0, 2] {
        let plain = record(|v| {
            short_burn(v);
            v.set_integer(Var::BurnProfile_, profile);
        });
        let lumpy = record(|v| {
            chunk(v);
            v.set_integer(Var::BurnProfile_, profile);
        });
        let p = StandParams::DEFAULT;
        let drop = 0.01 * (p.mass_live - p.mass_burnout);
        let (mut ramp_err, mut ramp_end) = (0.0f64, 0.0);
        for (a, b) in plain.iter().zip(&lumpy) {
            let (t, d) = (a[0], a[1] - b[1]);
            if t <= 0.5 + 1e-9 {
                // Before the chunk: the same mass, bit for bit.
                assert_eq!(d, 0.0, "t = {t}");
            } else if t <= 0.55 + 1e-9 {
                ramp_err = ramp_err.max((d - drop * (t - 0.5) / 0.05).abs() / drop);
                ramp_end = d;
            } else {
                // After: the propellant left is scaled, the extra loss shrinks
                // with it, to zero at burnout.
                assert!(
                    d > 0.0 && d <= drop * (1.0 + 1e-12) || t >= 1.1 - 1e-9,
                    "t = {t}"
                );
            }
        }
        let last = lumpy.last().unwrap();
        println!(
            "burn_profile {profile}: chunk drop {ramp_end:.6} kg at its end (expected {drop:.6} kg), \
             ramp within {ramp_err:.2e} of linear; burnout mass {} (mass_burnout {})",
            last[1], p.mass_burnout
        );
        // The difference of two ~8,000 kg masses: rounding ~1e-12 kg of 68 kg.
        assert!(ramp_err <= 1e-10);
        assert!((ramp_end - drop).abs() <= 1e-10 * drop);
        // The carcass keeps its mass: burnout mass unchanged.
        assert_eq!(last[1], p.mass_burnout);
        assert!(lumpy.iter().all(|r| r[2] == (p.k / r[1]).sqrt()));

        // The coefficients follow the mass through the chunk.
        let mut q = short_burn_params(if profile == 0 {
            BurnProfile::Linear
        } else {
            BurnProfile::Tabulated(BURN_TABLE_PROGRESSIVE)
        });
        q.chunk_fraction = 0.01;
        q.chunk_time = 0.5;
        q.chunk_duration = 0.05;
        let d = coefficient_deviation(&q);
        println!("burn_profile {profile} with chunk: coefficients vs burned-mass fraction {d:.2e}");
        assert!(d <= 1e-13);
    }
}

#[test]
fn chunk_and_mass_step_compose() {
    let mut p = short_burn_params(BurnProfile::Tabulated(BURN_TABLE_REGRESSIVE));
    p.chunk_fraction = 0.01;
    p.chunk_time = 0.5;
    p.chunk_duration = 0.05;
    let mut q = p;
    q.mass_step = -250.0;
    q.t_mass_step = 0.52;
    // During the chunk and after: the step adds to the chunked burn exactly;
    // the coefficients other than the mass do not see the step.
    for k in 0..1200 {
        let t = k as f64 * 1e-3;
        let step = if t >= 0.52 { -250.0 } else { 0.0 };
        assert_eq!(burn(&q, t), burn(&p, t) + step, "t = {t}");
        let (cp, cq) = (coefficients(&p, t), coefficients(&q, t));
        assert_eq!(cq.mass, cp.mass + step);
        assert_eq!(cq.inertia, cp.inertia);
        assert_eq!(cq.k_coupling, cp.k_coupling);
    }
    let rec = record(|v| {
        chunk(v);
        v.set_integer(Var::BurnProfile_, 3);
        v.set_real(Var::MassStep, -250.0);
        v.set_real(Var::TMassStep, 0.52);
    });
    for r in &rec {
        assert_eq!(r[1], burn(&q, r[0]));
        assert_eq!(r[2], (q.k / r[1]).sqrt());
    }
    println!(
        "chunk + mass step: mass at 0.6 s {:.3} kg, final {:.3} kg",
        rec[599][1],
        rec.last().unwrap()[1]
    );
}

#[test]
fn chunk_corners_inside_internal_steps_cost_no_accuracy() {
    // Shaker at 12 Hz (near ωn mid-burn), 1-DOF; z at 0.8 s against a 100×
    // finer internal step, with the ramp's corners on the 1 ms grid
    // (0.5 s, 0.55 s) and inside its steps (0.500053 s, 0.550053 s; also
    // inside the reference's 10 µs steps).
    let omega = TWO_PI * 12.0;
    let z_at = |chunk_time: f64, dt: f64| {
        let mut sim = Sim::new(|v| {
            fixed_shaker(v, omega);
            v.set_real(Var::TIgnition, 0.1);
            v.set_real(Var::TBurn, 1.0);
            v.set_real(Var::InternalStep, dt);
            v.set_real(Var::ChunkFraction, 0.01);
            v.set_real(Var::ChunkTime, chunk_time);
            v.set_real(Var::ChunkDuration, 0.05);
        });
        let mut peak = 0.0f64;
        sim.run(1e-3, 800, |s| peak = peak.max(s.real(Var::Z).abs()));
        (sim.real(Var::Z), peak, sim.real(Var::Mass))
    };
    let error = |chunk_time: f64| {
        let (z, peak, _) = z_at(chunk_time, 1e-3);
        (z - z_at(chunk_time, 1e-5).0) / peak
    };
    let (on_grid, inside) = (error(0.5), error(0.500053));
    let p = StandParams::DEFAULT;
    let mass = 0.5 * (p.mass_live + p.mass_burnout);
    let rate_jump = 0.01 * (p.mass_live - p.mass_burnout) / 0.05;
    // A corner is a jump ΔM' in dM/dt, so a jump J = (ΔM'/M)·ω²|Z| in the
    // slope of Z'' = −(KZ + …)/M. A quadrature rule of RK4's stages
    // (Simpson) misses ∫ of such a kink inside a step by up to J·h²/24, a
    // one-off error J·h²/24/ω in the amplitude: (ΔM'/M)·ω·h²/24 of it, at
    // h = 1 ms, for a step that straddles a corner.
    let per_corner = rate_jump / mass * omega * 1e-6 / 24.0;
    println!(
        "error of z at 0.8 s (vs 100x finer step, of the peak): corners on the grid {on_grid:.2e}, \
         inside steps {inside:.2e}; a straddled corner would cost {per_corner:.2e}"
    );
    // The corners are breakpoints of the stepping: inside grid cells they
    // cost nothing beyond the method's own error (both ~1e-8), far below
    // what one straddled corner would.
    assert!(on_grid.abs() < 1e-7 && inside.abs() < 1e-7);
    assert!((inside - on_grid).abs() <= 0.1 * per_corner);
}
