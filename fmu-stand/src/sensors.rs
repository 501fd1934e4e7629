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

use rand_core::RngCore;
use rand_distr::{Distribution, StandardNormal};

use crate::ziggurat::ZIG_NORM_X;

/// SplitMix64's increment, the golden gamma.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64 (Steele, Lea & Flood 2014): a small, good 64-bit mixer.
#[inline(always)]
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(GAMMA);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// SplitMix64's stream from a hashed state s: the generator of one cell's
/// normal deviates, draw k being [`splitmix64`] of s + k·γ. The first two
/// draws are given, computed ahead (a cell's two deviates take at least
/// two draws; the ziggurat's rare rejections take more, computed here).
struct CellRng {
    ahead: [u64; 2],
    drawn: usize,
    /// s + k·γ for the next draw k ≥ 2.
    state: u64,
}

impl CellRng {
    /// The stream of state `s`, its first two draws `ahead`.
    #[inline(always)]
    fn with_ahead(s: u64, ahead: [u64; 2]) -> Self {
        CellRng {
            ahead,
            drawn: 0,
            state: s.wrapping_add(GAMMA.wrapping_mul(2)),
        }
    }

    /// The stream of state `s`.
    #[inline(always)]
    fn new(s: u64) -> Self {
        CellRng::with_ahead(s, [splitmix64(s), splitmix64(s.wrapping_add(GAMMA))])
    }

    /// The front and the rear deviate: two successive ziggurat deviates
    /// (rand_distr's `StandardNormal`, exact) from the stream.
    #[inline(always)]
    fn pair(mut self) -> (f64, f64) {
        let front = StandardNormal.sample(&mut self);
        (front, StandardNormal.sample(&mut self))
    }
}

impl RngCore for CellRng {
    #[inline(always)]
    fn next_u64(&mut self) -> u64 {
        if let Some(&x) = self.ahead.get(self.drawn) {
            self.drawn += 1;
            return x;
        }
        let x = splitmix64(self.state);
        self.state = self.state.wrapping_add(GAMMA);
        x
    }

    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    fn fill_bytes(&mut self, dst: &mut [u8]) {
        rand_core::impls::fill_bytes_via_next(self, dst)
    }
}

/// Two independent standard normal samples for (`seed`, `index`), the
/// front and the rear sensor's: a pure function, so the noise at internal
/// step `index` does not depend on how the steps were grouped into
/// communication steps. Two successive ziggurat deviates (rand_distr's
/// `StandardNormal`, exact) from a SplitMix64 stream started at the hash
/// of the seed and the index.
pub fn sensor_noise(seed: i32, index: u64) -> (f64, f64) {
    cell_noise(seed_key(seed), index)
}

/// The seed's key, the part of the cells' hash they share.
fn seed_key(seed: i32) -> u64 {
    splitmix64(u64::from(seed as u32) ^ 0xD1B5_4A32_D192_ED03)
}

/// [`sensor_noise`] of cell `index` for the seed's key.
#[inline(always)]
fn cell_noise(key: u64, index: u64) -> (f64, f64) {
    CellRng::new(splitmix64(key ^ index)).pair()
}

/// Cells whose streams' states and first draws are hashed together, lane
/// by lane (in vector registers where the target has them).
const BLOCK: usize = 4;

/// The states s = splitmix64(key ^ k) of the cells k of `cells` and the
/// first two draws of their streams.
#[inline(always)]
fn hash_block(key: u64, cells: [u64; BLOCK]) -> [[u64; BLOCK]; 3] {
    let s = cells.map(|k| splitmix64(key ^ k));
    let d0 = s.map(splitmix64);
    let d1 = s.map(|s| splitmix64(s.wrapping_add(GAMMA)));
    [s, d0, d1]
}

/// Cells hashed at a time (whole blocks) before their deviates are drawn
/// (the ten of a 1 ms communication step in one chunk).
const CHUNK: usize = 3 * BLOCK;

/// The cells k0 … k0 + n − 1 of a chunk hashed ([`hash_block`]): each
/// one's state s and the first two draws d0, d1 of its stream (the lanes
/// past the n-th up to a block's end hashed too, those past that block
/// zero).
struct Chunk {
    s: [u64; CHUNK],
    d0: [u64; CHUNK],
    d1: [u64; CHUNK],
}

impl Chunk {
    /// Cells `k0` … `k0` + `n` − 1 (n ≤ CHUNK) of the seed's `key`.
    #[inline(always)]
    fn hash(key: u64, k0: u64, n: usize) -> Chunk {
        let mut chunk = Chunk {
            s: [0; CHUNK],
            d0: [0; CHUNK],
            d1: [0; CHUNK],
        };
        let blocks = (chunk.s.chunks_exact_mut(BLOCK))
            .zip(chunk.d0.chunks_exact_mut(BLOCK))
            .zip(chunk.d1.chunks_exact_mut(BLOCK));
        for (i, ((s, d0), d1)) in blocks.take(n.div_ceil(BLOCK)).enumerate() {
            let k = k0 + (i * BLOCK) as u64;
            let [hs, h0, h1] = hash_block(key, std::array::from_fn(|j| k + j as u64));
            s.copy_from_slice(&hs);
            d0.copy_from_slice(&h0);
            d1.copy_from_slice(&h1);
        }
        chunk
    }

    /// [`sensor_noise`] of cell `i` of the chunk ([`cell_from`]).
    #[inline(always)]
    fn noise(&self, i: usize) -> [f64; 2] {
        cell_from(self.s[i], self.d0[i], self.d1[i])
    }

    /// [`sensor_noise`] of cells `cells` of the chunk in turn, each to `f`.
    #[inline(always)]
    fn each(&self, cells: std::ops::Range<usize>, mut f: impl FnMut([f64; 2])) {
        let (s, d0, d1) = (
            &self.s[cells.clone()],
            &self.d0[cells.clone()],
            &self.d1[cells],
        );
        for ((&s, &d0), &d1) in s.iter().zip(d0).zip(d1) {
            f(cell_from(s, d0, d1));
        }
    }
}

/// [`sensor_noise`] of the cell of state `s` whose stream's first two
/// draws are `d0`, `d1`: both deviates by the ziggurat's fast path where it
/// takes them (the usual case), else from the stream in full.
#[inline(always)]
fn cell_from(s: u64, d0: u64, d1: u64) -> [f64; 2] {
    let x = [fast_value(d0), fast_value(d1)];
    if (x[0].abs() < fast_limit(d0)) & (x[1].abs() < fast_limit(d1)) {
        x
    } else {
        let (front, rear) = cell_in_full(s, d0, d1);
        [front, rear]
    }
}

/// The ziggurat's fast path for one draw, as `StandardNormal` takes it:
/// the layer i from the draw's low 8 bits, u ∈ [−1, 1) from its high 52
/// (the float 2 + u of exponent 1, less 3), x = u·x_i, which is the
/// deviate if |x| < x_(i+1) ([`fast_limit`]).
#[inline(always)]
fn fast_value(draw: u64) -> f64 {
    let u = f64::from_bits((draw >> 12) | 0x4000_0000_0000_0000) - 3.0;
    u * ZIG_NORM_X[(draw & 0xff) as usize]
}

/// x_(i+1) of [`fast_value`]'s layer i.
#[inline(always)]
fn fast_limit(draw: u64) -> f64 {
    ZIG_NORM_X[(draw & 0xff) as usize + 1]
}

/// A cell off the fast path: the deviates of state `s`'s stream, whose
/// first two draws are `d0`, `d1`, in full.
#[cold]
#[inline(never)]
fn cell_in_full(s: u64, d0: u64, d1: u64) -> (f64, f64) {
    CellRng::with_ahead(s, [d0, d1]).pair()
}

/// The mean over the times [`from`, `to`] (in cells of the noise
/// process, from its start) of the front and rear noise processes, each
/// [`sensor_noise`] of cell k held over [k, k + 1): the cells' values
/// weighted by their overlap with the interval. For an interval inside one
/// cell (or of zero length) the cell's value. Ends within 1e-6 of a cell
/// boundary are on it, so that intervals on the cell grid add up exactly.
/// (Inlined: the stand's outputs compiled for AVX2 hash the cells four
/// lanes at a time and take a cell's two deviates together, the same
/// operations, the same bits.)
#[inline(always)]
pub fn sensor_noise_mean(seed: i32, from: f64, to: f64) -> (f64, f64) {
    // Non-negative throughout, where truncation is the floor and
    // truncating x + 0.5 rounds (far below 2^52 cells; the casts through
    // i64, one instruction each way).
    let snap = |x: f64| {
        let x = x.max(0.0);
        let r = (x + 0.5) as i64 as f64;
        if (x - r).abs() < 1e-6 {
            r
        } else {
            x
        }
    };
    let (a, b) = (snap(from), snap(to));
    let key = seed_key(seed);
    let first = a as i64;
    let k_first = first as f64;
    if b <= k_first + 1.0 {
        return cell_noise(key, first as u64);
    }
    // The cells first..=last, b past the first's end, a chunk at a time:
    // the first weighted by its overlap (k + 1) − a, the last by b − k,
    // those between by 1.
    let end = b as i64;
    let last = if end as f64 == b { end - 1 } else { end };
    let n = (last - first) as usize + 1;
    let first = first as u64;
    let mut chunk = Chunk::hash(key, first, n.min(CHUNK));
    let w = k_first + 1.0 - a;
    let mut sum = chunk.noise(0).map(|x| w * x);
    // Cells i … n − 2 between, of the chunk from cell `base` on.
    let (mut base, mut i) = (0, 1);
    loop {
        chunk.each(i - base..(n - 1).min(base + CHUNK) - base, |x| {
            sum = [sum[0] + x[0], sum[1] + x[1]];
        });
        if n - 1 < base + CHUNK {
            break;
        }
        base += CHUNK;
        i = base;
        chunk = Chunk::hash(key, first + base as u64, (n - base).min(CHUNK));
    }
    let (w, x) = (b - last as f64, chunk.noise(n - 1 - base));
    sum = [sum[0] + w * x[0], sum[1] + w * x[1]];
    let [front, rear] = sum;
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
        // The shape: the fourth moment (3 for a normal; its standard error
        // sqrt(96/2n) = 0.0155 over the 2n values: 4 of them) and the share
        // beyond 3 (0.27 %, the ziggurat's tail branch; binomial standard
        // error 0.008 %: 4 of them).
        let all: Vec<f64> = pairs.iter().flat_map(|p| [p.0, p.1]).collect();
        let m = all.len() as f64;
        let kurtosis = all.iter().map(|x| x.powi(4)).sum::<f64>() / m;
        let tail = all.iter().filter(|x| x.abs() > 3.0).count() as f64 / m;
        println!(
            "fourth moment {kurtosis:.4}, share beyond 3: {:.4} %",
            100.0 * tail
        );
        assert!((kurtosis - 3.0).abs() < 0.062);
        assert!((tail - 0.0026998).abs() < 0.00032);
        assert_eq!(sensor_noise(7, 5), sensor_noise(7, 5));
        assert_ne!(sensor_noise(7, 5), sensor_noise(8, 5));
    }

    /// A plain SplitMix64 stream from state s (draw k = splitmix64(s +
    /// k·γ)), counting its draws.
    struct PlainStream(u64, u64);

    impl RngCore for PlainStream {
        fn next_u64(&mut self) -> u64 {
            let x = splitmix64(self.0);
            self.0 = self.0.wrapping_add(GAMMA);
            self.1 += 1;
            x
        }
        fn next_u32(&mut self) -> u32 {
            (self.next_u64() >> 32) as u32
        }
        fn fill_bytes(&mut self, dst: &mut [u8]) {
            rand_core::impls::fill_bytes_via_next(self, dst)
        }
    }

    /// The mean with the cells hashed a block at a time and their deviates
    /// by the ziggurat's fast path, in both builds (the AVX2 one where the
    /// CPU has it), against the cells one by one from plain streams: the
    /// same bits, over intervals of 0 to 40 cells (up to four chunks) at
    /// every offset in a block.
    #[test]
    fn blocked_hashing_gives_the_cells_one_by_one() {
        let mut longer = 0u64;
        let mut reference = |seed: i32, a: f64, b: f64| {
            let (first, end) = (a as i64, b as i64);
            let key = seed_key(seed);
            let mut n = |k: i64| {
                let mut rng = PlainStream(splitmix64(key ^ k as u64), 0);
                let front: f64 = StandardNormal.sample(&mut rng);
                let rear: f64 = StandardNormal.sample(&mut rng);
                longer += u64::from(rng.1 > 2);
                (front, rear)
            };
            if b <= first as f64 + 1.0 {
                return n(first);
            }
            let last = if end as f64 == b { end - 1 } else { end };
            let w = first as f64 + 1.0 - a;
            let (f, r) = n(first);
            let (mut front, mut rear) = (w * f, w * r);
            for k in first + 1..last {
                let (f, r) = n(k);
                front += f;
                rear += r;
            }
            let w = b - last as f64;
            let (f, r) = n(last);
            front += w * f;
            rear += w * r;
            (front / (b - a), rear / (b - a))
        };
        let mut x = 1u64;
        for i in 0..20_000u64 {
            x = splitmix64(x);
            let seed = (x >> 40) as i32 - (1 << 23);
            let start = (x % 100_000) as f64 + [0.0, 0.25, 0.5][(i % 3) as usize];
            let length = (i % 41) as f64 + [0.0, 0.5][(i % 2) as usize];
            let (a, b) = (start, start + length);
            let expect = reference(seed, a, b);
            let got = sensor_noise_mean(seed, a, b);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (expect.0.to_bits(), expect.1.to_bits()),
                "seed {seed}, [{a}, {b}]"
            );
        }
        // The cells past the draws computed ahead (a deviate's first draw
        // rejected): the path where the stream goes on by itself.
        println!("cells that took more than two draws: {longer}");
        assert!(longer > 1000);
    }

    /// A stream of the given first draw, then SplitMix64's from state 1.
    struct FirstDraw(Option<u64>, PlainStream);

    impl RngCore for FirstDraw {
        fn next_u64(&mut self) -> u64 {
            self.0.take().unwrap_or_else(|| self.1.next_u64())
        }
        fn next_u32(&mut self) -> u32 {
            (self.next_u64() >> 32) as u32
        }
        fn fill_bytes(&mut self, dst: &mut [u8]) {
            rand_core::impls::fill_bytes_via_next(self, dst)
        }
    }

    /// The fast path against `StandardNormal` on a stream of that first
    /// draw: where the fast path takes the draw, the sample is its deviate
    /// from that draw alone, else the sample takes more. For every layer at
    /// u around ±x_(i+1)/x_i (where |u·x_i| crosses x_(i+1)), and at a
    /// million draws of SplitMix64.
    #[test]
    fn the_fast_path_is_standard_normals() {
        let check = |draw: u64| {
            let mut rng = FirstDraw(Some(draw), PlainStream(1, 0));
            let sample: f64 = StandardNormal.sample(&mut rng);
            let (x, fast) = (fast_value(draw), fast_value(draw).abs() < fast_limit(draw));
            assert_eq!(rng.1 .1 == 0, fast, "draw {draw:#x}");
            if fast {
                assert_eq!(sample.to_bits(), x.to_bits(), "draw {draw:#x}");
            }
            fast
        };
        let mut taken = 0;
        for i in 0..255 {
            let edge = ZIG_NORM_X[i + 1] / ZIG_NORM_X[i];
            for f in [3.0 + edge, 3.0 - edge] {
                // 2 + u's fraction bits (u = f − 3), a few ulps either side.
                let m = f.to_bits() & ((1 << 52) - 1);
                for m in m - 4..=m + 4 {
                    taken += u64::from(check((m << 12) | i as u64));
                }
            }
        }
        assert!(taken > 0 && taken < 255 * 18, "{taken}");
        let mut x = 0;
        let taken = (0..1_000_000)
            .filter(|_| {
                x = splitmix64(x);
                check(x)
            })
            .count();
        println!("the fast path took {taken} of a million draws");
        assert!(taken > 980_000);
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
