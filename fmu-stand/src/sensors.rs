//! Displacement sensors (A9 sign convention, Appendix B): front sensor
//! z_front = Z − ℓf ψ, rear sensor z_rear = Z + ℓr ψ, and the summed signal
//! fed to the comparator z_sensor = z_front + z_rear; optional independent
//! white measurement noise on each displacement sensor from a deterministic
//! generator (the summed signal carries the sum of both). The noise is a
//! process of independent values held over cells of a fixed length (its
//! band); a sample carries its mean over the sampling interval, as an
//! integrating converter does ([`sensor_noise_mean`]).

/// Front, rear and summed sensor displacements, m.
pub fn sensors(z: f64, pitch: f64, l_front: f64, l_rear: f64) -> (f64, f64, f64) {
    let front = z - l_front * pitch;
    let rear = z + l_rear * pitch;
    (front, rear, front + rear)
}

/// SplitMix64 (Steele, Lea & Flood 2014): a small, good 64-bit mixer.
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Uniform in (0, 1] from the top 53 bits.
fn unit_interval(x: u64) -> f64 {
    ((x >> 11) as f64 + 1.0) / (1u64 << 53) as f64
}

/// Two independent standard normal samples for (`seed`, `index`), the
/// front and the rear sensor's: a pure function, so the noise at internal
/// step `index` does not depend on how the steps were grouped into
/// communication steps. Box–Muller on two hashed uniforms, whose cosine and
/// sine branches are independent.
pub fn sensor_noise(seed: i32, index: u64) -> (f64, f64) {
    let key = splitmix64(u64::from(seed as u32) ^ 0xD1B5_4A32_D192_ED03);
    let a = splitmix64(key ^ index.wrapping_mul(2));
    let b = splitmix64(key ^ index.wrapping_mul(2).wrapping_add(1));
    let (u1, u2) = (unit_interval(a), unit_interval(b));
    let r = (-2.0 * u1.ln()).sqrt();
    let (sin, cos) = (std::f64::consts::TAU * u2).sin_cos();
    (r * cos, r * sin)
}

/// The mean over the times [`from`, `to`] (in cells of the noise
/// process, from its start) of the front and rear noise processes, each
/// [`sensor_noise`] of cell k held over [k, k + 1): the cells' values
/// weighted by their overlap with the interval. For an interval inside one
/// cell (or of zero length) the cell's value. Ends within 1e-6 of a cell
/// boundary are on it, so that intervals on the cell grid add up exactly.
pub fn sensor_noise_mean(seed: i32, from: f64, to: f64) -> (f64, f64) {
    let snap = |x: f64| {
        let x = x.max(0.0);
        if (x - x.round()).abs() < 1e-6 {
            x.round()
        } else {
            x
        }
    };
    let (a, b) = (snap(from), snap(to));
    let first = a.floor();
    if b <= first + 1.0 {
        return sensor_noise(seed, first as u64);
    }
    let (mut front, mut rear) = (0.0, 0.0);
    let mut k = first;
    while k < b {
        let overlap = b.min(k + 1.0) - a.max(k);
        let (f, r) = sensor_noise(seed, k as u64);
        front += overlap * f;
        rear += overlap * r;
        k += 1.0;
    }
    (front / (b - a), rear / (b - a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_convention() {
        let (f, r, s) = sensors(1.0, 0.1, 2.0, 3.0);
        assert!((f - 0.8).abs() < 1e-15 && (r - 1.3).abs() < 1e-15 && (s - 2.1).abs() < 1e-15);
    }

    #[test]
    fn noise_is_standard_normal_and_independent() {
        let n = 200_000u64;
        let pairs: Vec<(f64, f64)> = (0..n).map(|i| sensor_noise(7, i)).collect();
        let stats = |xs: Vec<f64>| {
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
            (mean, var)
        };
        let (mf, vf) = stats(pairs.iter().map(|p| p.0).collect());
        let (mr, vr) = stats(pairs.iter().map(|p| p.1).collect());
        let corr = pairs.iter().map(|p| (p.0 - mf) * (p.1 - mr)).sum::<f64>()
            / n as f64
            / (vf * vr).sqrt();
        // Lag-1 correlation of one channel (successive internal steps).
        let lag = pairs.windows(2).map(|w| w[0].0 * w[1].0).sum::<f64>() / (n - 1) as f64;
        println!(
            "noise over {n} samples: front mean {mf:.5} variance {vf:.5}, rear mean {mr:.5} \
             variance {vr:.5}, front-rear correlation {corr:.5}, lag-1 {lag:.5}"
        );
        // Standard error of the mean is 1/sqrt(n) = 0.0022, of the variance
        // sqrt(2/n) = 0.0032, of a correlation 1/sqrt(n); 4 standard errors.
        for (m, v) in [(mf, vf), (mr, vr)] {
            assert!(m.abs() < 0.009);
            assert!((v - 1.0).abs() < 0.013);
        }
        assert!(corr.abs() < 0.009);
        assert!(lag.abs() < 0.009);
        assert_eq!(sensor_noise(7, 5), sensor_noise(7, 5));
        assert_ne!(sensor_noise(7, 5), sensor_noise(8, 5));
    }

    #[test]
    fn the_mean_over_an_interval_weighs_the_cells_by_overlap() {
        let n = |k| sensor_noise(3, k);
        // Inside one cell, and zero length: the cell's value.
        assert_eq!(sensor_noise_mean(3, 4.2, 4.7), n(4));
        assert_eq!(sensor_noise_mean(3, 4.2, 4.2), n(4));
        // On the grid: the plain mean (ends off by rounding are on it).
        let (f, r) = sensor_noise_mean(3, 2.0, 5.0 - 1e-9);
        let mean = |g: fn((f64, f64)) -> f64| (g(n(2)) + g(n(3)) + g(n(4))) / 3.0;
        assert!((f - mean(|p| p.0)).abs() < 1e-15 && (r - mean(|p| p.1)).abs() < 1e-15);
        // Partial cells at both ends: 0.5 of cell 2, cell 3, 0.25 of cell 4.
        let (f, _) = sensor_noise_mean(3, 2.5, 4.25);
        let expect = (0.5 * n(2).0 + n(3).0 + 0.25 * n(4).0) / 1.75;
        assert!((f - expect).abs() < 1e-15);
        // Adjacent intervals add up to the interval they make.
        let (a, b) = (
            sensor_noise_mean(3, 1.3, 3.6).0,
            sensor_noise_mean(3, 3.6, 7.9).0,
        );
        let whole = sensor_noise_mean(3, 1.3, 7.9).0;
        assert!((2.3 * a + 4.3 * b - 6.6 * whole).abs() < 1e-13);
    }
}
