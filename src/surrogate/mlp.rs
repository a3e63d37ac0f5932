//! The feed-forward network itself: layers of weights and biases, hidden activations, a
//! linear output layer, batched forward passes, the gradient of the mean squared error by
//! back-propagation and the Jacobian of the residuals (for Levenberg–Marquardt).
//!
//! Samples are columns: a batch of `n` inputs is a `d_in × n` matrix, so each layer is one
//! matrix product `W·A + b·1ᵀ`. The parameter vector orders each layer's weights column by
//! column (nalgebra's storage order) followed by its biases, layer after layer.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::rng::SplitMix64;

/// Activation of the hidden layers (the output layer is always linear).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// Logistic sigmoid 1/(1+e^-x), thesis eq. 6.2.
    Sigmoid,
    /// Hyperbolic tangent ("tangent sigmoid").
    Tanh,
    /// max(0, x).
    Relu,
}

impl Activation {
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Activation::Sigmoid => 1.0 / (1.0 + (-x).exp()),
            Activation::Tanh => x.tanh(),
            Activation::Relu => x.max(0.0),
        }
    }

    /// Derivative expressed through the activation's output `a = f(x)`, which is what the
    /// forward pass keeps.
    pub fn derivative_from_output(self, a: f64) -> f64 {
        match self {
            Activation::Sigmoid => a * (1.0 - a),
            Activation::Tanh => 1.0 - a * a,
            Activation::Relu => {
                if a > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Activation::Sigmoid => "sigmoid",
            Activation::Tanh => "tanh",
            Activation::Relu => "relu",
        }
    }
}

impl std::str::FromStr for Activation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "sigmoid" | "logsig" | "logistic" => Ok(Activation::Sigmoid),
            "tanh" | "tansig" => Ok(Activation::Tanh),
            "relu" => Ok(Activation::Relu),
            other => Err(format!(
                "unknown activation `{other}` (sigmoid, tanh, relu)"
            )),
        }
    }
}

/// One dense layer: `weights` is `outputs × inputs`.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    pub weights: DMatrix<f64>,
    pub biases: DVector<f64>,
}

/// A multilayer perceptron `inputs → hidden[0] → … → outputs`. (Saved through
/// [`super::model`]'s row-major JSON form, not nalgebra's.)
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    pub activation: Activation,
    pub layers: Vec<Layer>,
}

/// Activations of every layer for a batch, kept for back-propagation: `outputs[0]` is the
/// input batch, `outputs[l]` the post-activation output of layer `l` (the last is linear).
pub struct ForwardPass {
    pub outputs: Vec<DMatrix<f64>>,
}

impl ForwardPass {
    pub fn prediction(&self) -> &DMatrix<f64> {
        self.outputs.last().expect("at least the input")
    }
}

impl Mlp {
    /// A network with random weights: Glorot-uniform for sigmoid/tanh, He-uniform for ReLU
    /// (so the first forward pass neither saturates nor dies), zero biases.
    pub fn new(
        inputs: usize,
        hidden: &[usize],
        outputs: usize,
        activation: Activation,
        rng: &mut SplitMix64,
    ) -> Mlp {
        let mut sizes = vec![inputs];
        sizes.extend_from_slice(hidden);
        sizes.push(outputs);
        let layers = sizes
            .windows(2)
            .map(|w| {
                let (fan_in, fan_out) = (w[0], w[1]);
                let limit = match activation {
                    Activation::Relu => (6.0 / fan_in as f64).sqrt(),
                    // The logistic sigmoid's slope at 0 is 1/4 of tanh's: widen by 4.
                    Activation::Sigmoid => 4.0 * (6.0 / (fan_in + fan_out) as f64).sqrt(),
                    Activation::Tanh => (6.0 / (fan_in + fan_out) as f64).sqrt(),
                };
                Layer {
                    weights: DMatrix::from_fn(fan_out, fan_in, |_, _| rng.range(-limit, limit)),
                    biases: DVector::zeros(fan_out),
                }
            })
            .collect();
        Mlp { activation, layers }
    }

    pub fn input_size(&self) -> usize {
        self.layers[0].weights.ncols()
    }

    pub fn output_size(&self) -> usize {
        self.layers.last().expect("a layer").weights.nrows()
    }

    /// Widths of the hidden layers.
    pub fn hidden_sizes(&self) -> Vec<usize> {
        self.layers[..self.layers.len() - 1]
            .iter()
            .map(|l| l.weights.nrows())
            .collect()
    }

    pub fn parameter_count(&self) -> usize {
        self.layers
            .iter()
            .map(|l| l.weights.len() + l.biases.len())
            .sum()
    }

    /// All weights and biases as one vector (layer by layer: weights column-major, biases).
    pub fn parameters(&self) -> DVector<f64> {
        let mut out = Vec::with_capacity(self.parameter_count());
        for l in &self.layers {
            out.extend_from_slice(l.weights.as_slice());
            out.extend_from_slice(l.biases.as_slice());
        }
        DVector::from_vec(out)
    }

    /// Set all weights and biases from a vector in the order of [`Mlp::parameters`].
    pub fn set_parameters(&mut self, theta: &DVector<f64>) {
        assert_eq!(theta.len(), self.parameter_count(), "parameter count");
        let mut at = 0;
        for l in &mut self.layers {
            let nw = l.weights.len();
            l.weights
                .as_mut_slice()
                .copy_from_slice(&theta.as_slice()[at..at + nw]);
            at += nw;
            let nb = l.biases.len();
            l.biases
                .as_mut_slice()
                .copy_from_slice(&theta.as_slice()[at..at + nb]);
            at += nb;
        }
    }

    /// Forward pass of a batch `x` (`inputs × n`), keeping every layer's output.
    pub fn forward(&self, x: &DMatrix<f64>) -> ForwardPass {
        let mut outputs = Vec::with_capacity(self.layers.len() + 1);
        outputs.push(x.clone());
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            let mut z = &l.weights * outputs.last().expect("previous layer");
            for mut col in z.column_iter_mut() {
                col += &l.biases;
            }
            if i < last {
                let f = self.activation;
                z.apply(|v| *v = f.apply(*v));
            }
            outputs.push(z);
        }
        ForwardPass { outputs }
    }

    /// Predictions for a batch `x` (`inputs × n`) as an `outputs × n` matrix.
    pub fn predict(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self.forward(x).outputs.pop().expect("the output layer")
    }

    /// Back-propagate `delta` (∂loss/∂output, `outputs × n`) through a stored pass and
    /// return ∂loss/∂θ in the order of [`Mlp::parameters`].
    fn backward(&self, pass: &ForwardPass, mut delta: DMatrix<f64>) -> DVector<f64> {
        let mut grads: Vec<(DMatrix<f64>, DVector<f64>)> = Vec::with_capacity(self.layers.len());
        for l in (0..self.layers.len()).rev() {
            let input = &pass.outputs[l];
            let grad_w = &delta * input.transpose();
            let grad_b = DVector::from_iterator(delta.nrows(), delta.row_iter().map(|r| r.sum()));
            grads.push((grad_w, grad_b));
            if l > 0 {
                let mut back = self.layers[l].weights.transpose() * &delta;
                let f = self.activation;
                back.zip_apply(input, |d, a| *d *= f.derivative_from_output(a));
                delta = back;
            }
        }
        let mut out = Vec::with_capacity(self.parameter_count());
        for (w, b) in grads.iter().rev() {
            out.extend_from_slice(w.as_slice());
            out.extend_from_slice(b.as_slice());
        }
        DVector::from_vec(out)
    }

    /// Mean squared error over all entries of `y` (`outputs × n`) and its gradient ∂/∂θ.
    pub fn mse_and_gradient(&self, x: &DMatrix<f64>, y: &DMatrix<f64>) -> (f64, DVector<f64>) {
        let pass = self.forward(x);
        let residual = pass.prediction() - y;
        let count = residual.len() as f64;
        let mse = residual.norm_squared() / count;
        let grad = self.backward(&pass, residual * (2.0 / count));
        (mse, grad)
    }

    /// Residuals `prediction − y`, flattened sample by sample (all outputs of sample 0,
    /// then sample 1, …), and their Jacobian ∂r/∂θ (`n·outputs × parameters`).
    pub fn residuals_and_jacobian(
        &self,
        x: &DMatrix<f64>,
        y: &DMatrix<f64>,
    ) -> (DVector<f64>, DMatrix<f64>) {
        let pass = self.forward(x);
        let residual = pass.prediction() - y;
        let (m, n) = (self.output_size(), x.ncols());
        let mut jac = DMatrix::zeros(n * m, self.parameter_count());
        // Offsets of each layer's block in θ.
        let mut offsets = Vec::with_capacity(self.layers.len());
        let mut at = 0;
        for l in &self.layers {
            offsets.push(at);
            at += l.weights.len() + l.biases.len();
        }
        let f = self.activation;
        for k in 0..m {
            // δ of the (linear) output layer for output k: the unit vector e_k per sample.
            let mut delta = DMatrix::zeros(m, n);
            delta.row_mut(k).fill(1.0);
            for l in (0..self.layers.len()).rev() {
                let input = &pass.outputs[l];
                let (rows, cols) = self.layers[l].weights.shape();
                let off = offsets[l];
                for s in 0..n {
                    let row = s * m + k;
                    for c in 0..cols {
                        let a = input[(c, s)];
                        for r in 0..rows {
                            jac[(row, off + c * rows + r)] = delta[(r, s)] * a;
                        }
                    }
                    for r in 0..rows {
                        jac[(row, off + rows * cols + r)] = delta[(r, s)];
                    }
                }
                if l > 0 {
                    let mut back = self.layers[l].weights.transpose() * &delta;
                    back.zip_apply(input, |d, a| *d *= f.derivative_from_output(a));
                    delta = back;
                }
            }
        }
        let flat = DVector::from_iterator(n * m, residual.iter().copied());
        (flat, jac)
    }
}
