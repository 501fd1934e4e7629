//! The 1963 power train (Figs 6, 7, 13; Appendix C): mag-amp lag
//! A2/(s+10), separately excited DC drive motor eqs (71)-(73), loaded by the
//! eccentric weights' reaction torque eq (70) (= eq (25)); eccentric-weight
//! force eqs (19)-(20) with the differential locked, F = mℓ·θ'²·sin θ.

/// Mag-amp: first-order lag from the net control current `current` (A) to
/// the armature voltage `voltage` (V): T·e6' = gain·i − e6, i.e. the
/// A2/(s+10) block with T = 0.1 s. Returns de6/dt, V/s.
#[inline]
pub fn mag_amp(voltage: f64, current: f64, gain: f64, time_constant: f64) -> f64 {
    (gain * current - voltage) / time_constant
}

/// Eccentric weights' vertical force, eqs (19)-(20): F = mℓ·θ'²·sin θ, N
/// (`sin_theta` = sin θ, computed once per right-hand side).
#[inline]
pub fn eccentric_weights(unbalance: f64, speed: f64, sin_theta: f64) -> f64 {
    unbalance * speed * speed * sin_theta
}

/// The DC drive motor and what it turns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveMotor {
    /// Armature resistance Ra, Ω.
    pub resistance: f64,
    /// Motor constant K1 (back-emf V·s/rad = torque N·m/A).
    pub constant: f64,
    /// Motor + force-generator inertia J, kg·m².
    pub inertia: f64,
    /// Viscous friction B, N·m·s/rad.
    pub damping: f64,
    /// Eccentric unbalance mℓ, kg·m.
    pub unbalance: f64,
    /// Eccentric arm ℓ, m.
    pub arm: f64,
}

impl DriveMotor {
    /// Shaft acceleration θ'' from eqs (71)-(73) with Tf of eq (70):
    ///
    /// Ia = (Em − K1 θ')/Ra                                (71)
    /// K1 Ia = J θ'' + B θ' + Tf                           (72), (73)
    /// Tf = mℓ[ℓθ'' + (Z'' + Zθ'²) cos θ + Z θ'' sin θ]    (70)
    ///
    /// Tf contains θ'', so it is solved for explicitly:
    /// θ'' = (K1 Ia − Bθ' − mℓ(Z'' + Zθ'²)cos θ) / (J + mℓℓ + mℓ Z sin θ).
    /// `z`, `z_accel` are the vertical displacement and acceleration of the
    /// rotor's centre (Z, Z'').
    pub fn acceleration(&self, voltage: f64, speed: f64, theta: f64, z: f64, z_accel: f64) -> f64 {
        self.acceleration_sin_cos(voltage, speed, theta.sin_cos(), z, z_accel)
    }

    /// [`DriveMotor::acceleration`] with (sin θ, cos θ) given, so the right-hand
    /// side computes them once for the force and the torque.
    #[inline]
    pub fn acceleration_sin_cos(
        &self,
        voltage: f64,
        speed: f64,
        (s, c): (f64, f64),
        z: f64,
        z_accel: f64,
    ) -> f64 {
        let armature_current = (voltage - self.constant * speed) / self.resistance;
        let torque = self.constant * armature_current;
        let ml = self.unbalance;
        let load = ml * (z_accel + z * speed * speed) * c;
        (torque - self.damping * speed - load) / (self.inertia + ml * self.arm + ml * z * s)
    }

    /// The reaction torque of eq (70) for given θ'' (for checks and logging).
    pub fn load_torque(&self, speed: f64, accel: f64, theta: f64, z: f64, z_accel: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        self.unbalance * (z * accel * s + self.arm * accel + (z_accel + z * speed * speed) * c)
    }

    /// Armature voltage that holds `speed` steady with no load torque:
    /// Em = K1 θ' + Ra·Bθ'/K1.
    pub fn holding_voltage(&self, speed: f64) -> f64 {
        self.constant * speed + self.resistance * self.damping * speed / self.constant
    }

    /// Mechanical time constant RaJ/K1², s (eq 32: θ/e6 = [K/(JRa)]/[s(s + K²/(JRa))]).
    pub fn time_constant(&self) -> f64 {
        self.resistance * self.inertia / (self.constant * self.constant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motor() -> DriveMotor {
        DriveMotor {
            resistance: 0.86,
            constant: 1.68,
            inertia: 0.33,
            damping: 0.01,
            unbalance: 0.02,
            arm: 0.03,
        }
    }

    #[test]
    fn explicit_solution_satisfies_eq_73() {
        let m = motor();
        let (v, w, th, z, za) = (120.0, 70.0, 0.7, 1e-3, 9.0);
        let acc = m.acceleration(v, w, th, z, za);
        let ia = (v - m.constant * w) / m.resistance;
        let residual =
            m.constant * ia - (m.inertia * acc + m.damping * w + m.load_torque(w, acc, th, z, za));
        assert!(residual.abs() < 1e-12, "residual {residual}");
    }

    #[test]
    fn holding_voltage_holds_speed() {
        let mut m = motor();
        m.unbalance = 0.0;
        assert!(
            m.acceleration(m.holding_voltage(50.0), 50.0, 0.3, 0.0, 0.0)
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn mag_amp_steady_state() {
        assert_eq!(mag_amp(3000.0 * 0.04, 0.04, 3000.0, 0.1), 0.0);
    }
}
