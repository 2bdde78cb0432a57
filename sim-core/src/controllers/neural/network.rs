//! EvoStick's network: a fully connected perceptron from the 25 RM1.1 inputs (24 sensor values
//! and a bias) to the 2 wheel outputs, with NEAT's steepened sigmoid, no hidden layer and no
//! recurrence (50 weights).

use crate::controllers::pfsm::rm12::MAX_SPEED_CM_S;
use crate::robot_api::Actuation;

/// Number of network inputs: 24 sensor values and the bias (see [`super::inputs`]).
pub const N_INPUTS: usize = 25;
/// Number of network outputs: left wheel, right wheel.
pub const N_OUTPUTS: usize = 2;
/// Number of weights (one per input-output link).
pub const N_WEIGHTS: usize = N_INPUTS * N_OUTPUTS;
/// Largest allowed weight magnitude: EvoStick clips every weight to [-5, 5].
pub const WEIGHT_LIMIT: f64 = 5.0;
/// Slope of NEAT's steepened logistic `1 / (1 + exp(-4.924273 x))`.
pub const SIGMOID_SLOPE: f64 = 4.924273;

/// NEAT's steepened logistic: `1 / (1 + exp(-4.924273 x))`, in [0, 1], 0.5 at x = 0.
#[inline]
pub fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-SIGMOID_SLOPE * x).exp())
}

/// Maps an output in [0, 1] linearly to a wheel speed in [-12, +12] cm/s (0.5 is a stopped
/// wheel; speeds below 0.5 drive the wheel backwards).
#[inline]
pub fn output_to_speed(output: f64) -> f64 {
    (2.0 * output - 1.0) * MAX_SPEED_CM_S
}

/// Why a weight vector is not a valid EvoStick network.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NetworkError {
    /// A weight is NaN or infinite.
    #[error("weight {index} = {value} is not a finite number")]
    NonFinite {
        /// Index of the weight (see [`Network`] for the order).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A weight lies outside [-5, 5].
    #[error("weight {index} = {value} is outside [-{WEIGHT_LIMIT}, {WEIGHT_LIMIT}]")]
    OutOfRange {
        /// Index of the weight (see [`Network`] for the order).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A weight list does not have exactly [`N_WEIGHTS`] entries.
    #[error("expected {N_WEIGHTS} weights, got {0}")]
    Length(usize),
}

/// EvoStick's perceptron: 25 inputs, 2 outputs, 50 weights in [-5, 5].
///
/// # Weight order
/// `weights[o * 25 + i]` is the weight of the link from input `i` (the indices of
/// [`super::inputs`]; input 24 is the bias, always 1) to output `o` (0 = left wheel, 1 = right
/// wheel). So weights 0..25 drive the left wheel and 25..50 the right one. In NEAT's genome
/// numbering (sensor nodes 1-24, bias node 25, output nodes 26-27) this is the link from node
/// `i + 1` to node `26 + o`.
///
/// # Activation
/// `output_o = sigmoid(Σ_i weights[o * 25 + i] * input_i)` with [`sigmoid`] (slope 4.924273), then
/// wheel speed `o` = [`output_to_speed`]`(output_o)` in cm/s. One pass, no state: flushing the
/// network (done by the reference at reset and state entry) is a no-op.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    weights: [f64; N_WEIGHTS],
}

impl Network {
    /// A network with these weights, checked: every weight must be finite and in [-5, 5]. The
    /// error names the first bad weight's index and value.
    pub fn new(weights: [f64; N_WEIGHTS]) -> Result<Network, NetworkError> {
        for (index, &value) in weights.iter().enumerate() {
            if !value.is_finite() {
                return Err(NetworkError::NonFinite { index, value });
            }
            if value.abs() > WEIGHT_LIMIT {
                return Err(NetworkError::OutOfRange { index, value });
            }
        }
        Ok(Network { weights })
    }

    /// A network from a slice of exactly [`N_WEIGHTS`] weights, checked as by [`Network::new`].
    pub fn from_slice(weights: &[f64]) -> Result<Network, NetworkError> {
        let weights: [f64; N_WEIGHTS] = weights
            .try_into()
            .map_err(|_| NetworkError::Length(weights.len()))?;
        Network::new(weights)
    }

    /// The weights, in the order documented on [`Network`].
    pub fn weights(&self) -> &[f64; N_WEIGHTS] {
        &self.weights
    }

    /// The weight of the link from input `input` to output `output`.
    ///
    /// # Panics
    /// If `input >= 25` or `output >= 2`.
    pub fn weight(&self, output: usize, input: usize) -> f64 {
        assert!(input < N_INPUTS && output < N_OUTPUTS, "no such link");
        self.weights[output * N_INPUTS + input]
    }

    /// The two outputs in [0, 1] for `inputs`.
    pub fn activate(&self, inputs: &[f64; N_INPUTS]) -> [f64; N_OUTPUTS] {
        std::array::from_fn(|o| {
            let row = &self.weights[o * N_INPUTS..(o + 1) * N_INPUTS];
            let sum: f64 = row.iter().zip(inputs).map(|(w, x)| w * x).sum();
            sigmoid(sum)
        })
    }

    /// The wheel speeds (cm/s, in [-12, 12]) for `inputs`: output 0 drives the left wheel, output 1
    /// the right one.
    pub fn wheels(&self, inputs: &[f64; N_INPUTS]) -> Actuation {
        let [left, right] = self.activate(inputs);
        Actuation::new(output_to_speed(left), output_to_speed(right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs_with_bias() -> [f64; N_INPUTS] {
        let mut x = [0.0; N_INPUTS];
        x[N_INPUTS - 1] = 1.0;
        x
    }

    #[test]
    fn sigmoid_and_output_mapping() {
        assert_eq!(sigmoid(0.0), 0.5);
        assert!((sigmoid(1.0) - 1.0 / (1.0 + (-4.924273f64).exp())).abs() < 1e-15);
        assert!((sigmoid(0.3) + sigmoid(-0.3) - 1.0).abs() < 1e-15);
        assert!(sigmoid(5.0) > 0.999_999 && sigmoid(-5.0) < 1e-6);
        assert_eq!(output_to_speed(0.5), 0.0);
        assert_eq!(output_to_speed(1.0), 12.0);
        assert_eq!(output_to_speed(0.0), -12.0);
        assert_eq!(output_to_speed(0.75), 6.0);
    }

    #[test]
    fn zero_weights_stop_both_wheels() {
        let net = Network::new([0.0; N_WEIGHTS]).unwrap();
        let mut x = inputs_with_bias();
        x[3] = 0.7;
        x[20] = 0.4;
        assert_eq!(net.activate(&x), [0.5, 0.5]);
        assert_eq!(net.wheels(&x), Actuation::STOP);
    }

    #[test]
    fn large_bias_weights_drive_at_full_speed() {
        let mut w = [0.0; N_WEIGHTS];
        w[24] = 5.0; // bias -> left
        w[25 + 24] = 5.0; // bias -> right
        let net = Network::new(w).unwrap();
        let a = net.wheels(&inputs_with_bias());
        // sigmoid(5) = 1 - 2e-11: within 1e-9 cm/s of full speed.
        assert!((a.left_cm_s - 12.0).abs() < 1e-9 && (a.right_cm_s - 12.0).abs() < 1e-9);
        // A negative bias on the right wheel only: spin on the spot.
        w[25 + 24] = -5.0;
        let a = Network::new(w).unwrap().wheels(&inputs_with_bias());
        assert!((a.left_cm_s - 12.0).abs() < 1e-9 && (a.right_cm_s + 12.0).abs() < 1e-9);
    }

    #[test]
    fn weight_order_is_output_major() {
        let w: [f64; N_WEIGHTS] = std::array::from_fn(|k| (k as f64 - 25.0) / 10.0);
        let net = Network::new(w).unwrap();
        assert_eq!(net.weight(0, 0), w[0]);
        assert_eq!(net.weight(0, 24), w[24]);
        assert_eq!(net.weight(1, 0), w[25]);
        assert_eq!(net.weight(1, 7), w[32]);
        // One input at a time selects one weight per output.
        for i in 0..N_INPUTS {
            let mut x = [0.0; N_INPUTS];
            x[i] = 0.5;
            let y = net.activate(&x);
            assert_eq!(y[0], sigmoid(0.5 * w[i]), "input {i} -> left");
            assert_eq!(y[1], sigmoid(0.5 * w[25 + i]), "input {i} -> right");
        }
        assert_eq!(net.weights(), &w);
    }

    #[test]
    fn weights_are_validated() {
        assert!(Network::new([5.0; N_WEIGHTS]).is_ok());
        assert!(Network::new([-5.0; N_WEIGHTS]).is_ok());
        let mut w = [0.0; N_WEIGHTS];
        w[17] = 5.000_001;
        let e = Network::new(w).unwrap_err();
        assert_eq!(
            e,
            NetworkError::OutOfRange {
                index: 17,
                value: 5.000_001
            }
        );
        let msg = e.to_string();
        assert!(msg.contains("17") && msg.contains("5.000001"), "{msg}");
        w[17] = 0.0;
        w[42] = f64::NAN;
        let msg = Network::new(w).unwrap_err().to_string();
        assert!(msg.contains("42") && msg.contains("NaN"), "{msg}");
        w[42] = f64::NEG_INFINITY;
        assert!(matches!(
            Network::new(w),
            Err(NetworkError::NonFinite { index: 42, .. })
        ));
        w[42] = -6.0;
        assert!(matches!(
            Network::new(w),
            Err(NetworkError::OutOfRange { index: 42, .. })
        ));
        assert_eq!(
            Network::from_slice(&[0.0; 49]),
            Err(NetworkError::Length(49))
        );
        assert!(Network::from_slice(&[1.0; N_WEIGHTS]).is_ok());
    }
}
