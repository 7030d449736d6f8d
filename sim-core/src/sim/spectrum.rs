//! Spectra of recorded signals: Welch's averaged periodogram (Hann window, half overlap) and
//! the peak near a frequency, for resonances measured on a running simulation.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// One-sided power spectral density of a uniformly sampled signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Frequencies, Hz (0 to the Nyquist frequency).
    pub freq_hz: Vec<f64>,
    /// Power spectral density, (signal unit)^2 / Hz.
    pub density: Vec<f64>,
}

/// Hann window of `n` points and the sum of its squares.
fn hann(n: usize) -> (Vec<f64>, f64) {
    let w: Vec<f64> = (0..n)
        .map(|k| 0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / n as f64).cos())
        .collect();
    let w2 = w.iter().map(|v| v * v).sum();
    (w, w2)
}

/// The FFTs of the windowed, mean-removed segments of `x` (`n` samples, half overlap).
fn segment_ffts(x: &[f64], n: usize) -> Vec<Vec<Complex<f64>>> {
    let (window, _) = hann(n);
    let fft = FftPlanner::new().plan_fft_forward(n);
    let mut out = Vec::new();
    let mut start = 0;
    while start + n <= x.len() {
        let seg = &x[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        let mut buf: Vec<Complex<f64>> = seg
            .iter()
            .zip(&window)
            .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
            .collect();
        fft.process(&mut buf);
        buf.truncate(n / 2 + 1);
        out.push(buf);
        start += n / 2;
    }
    out
}

/// Welch's estimate of the one-sided PSD of `x` sampled at `rate_hz`: segments of
/// `segment_len` samples (Hann window) overlapping by half, the mean removed from each.
/// Empty when `x` is shorter than one segment.
pub fn welch_psd(x: &[f64], rate_hz: f64, segment_len: usize) -> Psd {
    let n = segment_len.max(8);
    if x.len() < n || rate_hz.is_nan() || rate_hz <= 0.0 {
        return Psd::on_bins(0, rate_hz, Vec::new());
    }
    let segs = segment_ffts(x, n);
    let (_, w2) = hann(n);
    let scale = 1.0 / (rate_hz * w2 * segs.len() as f64);
    let density = (0..n / 2 + 1)
        .map(|k| {
            // one-sided: double every bin but DC and Nyquist
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                1.0
            } else {
                2.0
            };
            segs.iter().map(|s| s[k].norm_sqr()).sum::<f64>() * scale * one_sided
        })
        .collect();
    Psd::on_bins(n, rate_hz, density)
}

/// The H1 estimate of the transfer function from `input` to `output` (same rate, same
/// length): `S_xy / S_xx` averaged over Welch segments, which removes the input's spectral
/// shape (a measured frequency response, as a shaker test gives). Returns the gain squared
/// `|H1|^2` per frequency as a [`Psd`] (so [`Psd::peak_hz`] finds the resonance).
pub fn transfer_h1(input: &[f64], output: &[f64], rate_hz: f64, segment_len: usize) -> Psd {
    let n = segment_len.max(8);
    let len = input.len().min(output.len());
    if len < n || rate_hz.is_nan() || rate_hz <= 0.0 {
        return Psd::on_bins(0, rate_hz, Vec::new());
    }
    let (xi, yo) = (
        segment_ffts(&input[..len], n),
        segment_ffts(&output[..len], n),
    );
    let density = (0..n / 2 + 1)
        .map(|k| {
            let sxy: Complex<f64> = xi.iter().zip(&yo).map(|(x, y)| x[k].conj() * y[k]).sum();
            let sxx: f64 = xi.iter().map(|x| x[k].norm_sqr()).sum();
            if sxx > 0.0 {
                (sxy / sxx).norm_sqr()
            } else {
                0.0
            }
        })
        .collect();
    Psd::on_bins(n, rate_hz, density)
}

impl Psd {
    /// `density` on the one-sided FFT bins of `n` samples at `rate_hz` (empty for `n = 0`).
    fn on_bins(n: usize, rate_hz: f64, density: Vec<f64>) -> Self {
        let bins = if n == 0 { 0 } else { n / 2 + 1 };
        Self {
            freq_hz: (0..bins).map(|k| k as f64 * rate_hz / n as f64).collect(),
            density,
        }
    }

    /// The frequency of the largest density within `[f_lo_hz, f_hi_hz]` (Hz), refined by a
    /// parabola through the peak bin and its neighbours on the log density; `None` when the
    /// band holds no bin.
    pub fn peak_hz(&self, f_lo_hz: f64, f_hi_hz: f64) -> Option<f64> {
        let (k, _) = self
            .freq_hz
            .iter()
            .zip(&self.density)
            .enumerate()
            .filter(|(_, (f, _))| **f >= f_lo_hz && **f <= f_hi_hz)
            .max_by(|a, b| a.1.1.total_cmp(b.1.1))?;
        if k == 0 || k + 1 >= self.density.len() {
            return Some(self.freq_hz[k]);
        }
        let l = |i: usize| self.density[i].max(f64::MIN_POSITIVE).ln();
        let (a, b, c) = (l(k - 1), l(k), l(k + 1));
        let den = a - 2.0 * b + c;
        let offset = if den < 0.0 { 0.5 * (a - c) / den } else { 0.0 };
        let df = self.freq_hz[1] - self.freq_hz[0];
        Some(self.freq_hz[k] + offset.clamp(-0.5, 0.5) * df)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_has_its_power_at_its_frequency() {
        // 1 mm amplitude at 6.3 Hz: variance 0.5e-6 m^2, all near 6.3 Hz.
        let rate = 1000.0;
        let x: Vec<f64> = (0..200_000)
            .map(|k| 1e-3 * (std::f64::consts::TAU * 6.3 * k as f64 / rate).sin())
            .collect();
        let p = welch_psd(&x, rate, 16_384);
        let f = p.peak_hz(1.0, 20.0).unwrap();
        assert!((f - 6.3).abs() < 0.01, "{f}");
        let df = p.freq_hz[1];
        let variance: f64 = p.density.iter().sum::<f64>() * df;
        assert!((variance / 0.5e-6 - 1.0).abs() < 0.02, "{variance}");
        assert!(welch_psd(&x[..10], rate, 16).freq_hz.is_empty());
    }

    #[test]
    fn h1_of_a_filtered_signal_is_the_filter() {
        // y[k] = 0.5 x[k] + 0.5 x[k-1] (a two-tap average): |H|^2 = cos^2(pi f / fs).
        let rate = 1000.0;
        let mut state = 12345u64;
        let x: Vec<f64> = (0..100_000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let y: Vec<f64> = (0..x.len())
            .map(|k| 0.5 * x[k] + if k > 0 { 0.5 * x[k - 1] } else { 0.0 })
            .collect();
        let h = transfer_h1(&x, &y, rate, 1024);
        for (f, g) in h.freq_hz.iter().zip(&h.density).step_by(50) {
            let expect = (std::f64::consts::PI * f / rate).cos().powi(2);
            assert!((g - expect).abs() < 0.01, "{f} Hz: {g} vs {expect}");
        }
    }
}
