//! Optical displacement sensor (thesis section 5.2: "the displacement of the blade is measured
//! with an optic sensor"), at a chosen position, with seeded, reproducible Gaussian noise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use super::ActuatorError;
use crate::validate::check_range;

/// Parameters of the optical displacement sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, default)]
pub struct SensorParams {
    /// Position along the blade from the clamp (m). Assumed 0.7 m: the thesis gives no
    /// position (x_s of Figure 5.14); near the node of mode 3 (x/L = 0.868), so the 2-mode
    /// designs do not spill over onto mode 3, near the tip for a large signal, and clear of the
    /// air jet on the last L_N = 50 mm.
    pub position_m: f64,
    /// RMS of the white measurement noise per controller sample (m). Assumed 1 um, a typical
    /// optical triangulation sensor resolution at kHz bandwidth (the thesis names no sensor
    /// model).
    pub noise_rms_m: f64,
    /// Seed of the noise generator (its own ChaCha8 stream [`SENSOR_NOISE_STREAM`] of the
    /// seed, so a scenario's one seed drives the load and the sensor independently).
    pub seed: u64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            position_m: 0.7,
            noise_rms_m: 1e-6,
            seed: 1,
        }
    }
}

impl SensorParams {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range("sensor.position_m", self.position_m, 0.0, 10.0, "m")?;
        check_range("sensor.noise_rms_m", self.noise_rms_m, 0.0, 0.01, "m")?;
        Ok(())
    }
}

/// The ChaCha8 stream of a seed that the sensor noise draws from (the load uses stream 0).
pub const SENSOR_NOISE_STREAM: u64 = 2;

fn noise_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(SENSOR_NOISE_STREAM);
    rng
}

/// A sensor with its noise generator (ChaCha8, reproducible from the seed).
#[derive(Debug, Clone)]
pub struct OpticalSensor {
    params: SensorParams,
    rng: ChaCha8Rng,
    normal: Normal<f64>,
}

impl OpticalSensor {
    /// A sensor with validated parameters.
    pub fn new(params: SensorParams) -> Result<Self, ActuatorError> {
        params.validate()?;
        let normal = Normal::new(0.0, params.noise_rms_m)
            .map_err(|e| ActuatorError::Inconsistent(format!("sensor noise: {e}")))?;
        Ok(Self {
            params,
            rng: noise_rng(params.seed),
            normal,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    /// Position along the blade (m).
    pub fn position_m(&self) -> f64 {
        self.params.position_m
    }

    /// One reading (m): the true displacement at the sensor plus a fresh noise sample.
    pub fn measure_m(&mut self, true_displacement_m: f64) -> f64 {
        true_displacement_m + self.normal.sample(&mut self.rng)
    }

    /// Restarts the noise sequence from the seed.
    pub fn reset(&mut self) {
        self.rng = noise_rng(self.params.seed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_seeded_and_has_the_asked_rms() {
        let p = SensorParams::default();
        let mut a = OpticalSensor::new(p).expect("valid");
        let mut b = OpticalSensor::new(p).expect("valid");
        let n = 20_000;
        let mut sum2 = 0.0;
        let mut sum = 0.0;
        for _ in 0..n {
            let x = a.measure_m(1e-3);
            assert_eq!(x, b.measure_m(1e-3));
            sum += x - 1e-3;
            sum2 += (x - 1e-3).powi(2);
        }
        let rms = (sum2 / n as f64).sqrt();
        assert!((rms - 1e-6).abs() < 0.025e-6, "rms {rms}");
        assert!((sum / n as f64).abs() < 0.05e-6);
        a.reset();
        let mut c = OpticalSensor::new(p).expect("valid");
        assert_eq!(a.measure_m(0.0), c.measure_m(0.0));
        let other = OpticalSensor::new(SensorParams { seed: 2, ..p })
            .expect("valid")
            .measure_m(0.0);
        assert_ne!(other, OpticalSensor::new(p).expect("valid").measure_m(0.0));
    }

    #[test]
    fn bad_noise_is_rejected() {
        let p = SensorParams {
            noise_rms_m: -1.0,
            ..SensorParams::default()
        };
        assert!(
            OpticalSensor::new(p)
                .unwrap_err()
                .to_string()
                .contains("noise_rms_m")
        );
    }
}
