//! The noise of the measurements, given or estimated from the residuals by variance
//! components, and the residual weights it gives.
//!
//! Each residual's covariance is a sum of two components (the tracker's and the encoders'),
//! propagated through the residual's sensitivities `D_t`, `D_e`
//! ([`crate::model::residual`](mod@crate::model::residual)):
//!
//! ```text
//! Sigma_i = (sigma_t^2 D_t D_t^T + sigma_e^2 D_e D_e^T) / w_i,    W_i = L_i^-1,  L_i L_i^T = Sigma_i
//! ```
//!
//! Weighted this way the joint-space residuals are as efficient as the Cartesian ones (to
//! first order one is a linear map of the other, and the weights follow the map).
//!
//! # Estimation (Forstner's iterated variance components)
//!
//! At a fit with whitened residuals `v_i = W_i r_i` and the whitened Jacobian of the free
//! parameters (prior rows included) `A`, hat matrix blocks `H_ii = A_i (A^T A)^-1 A_i^T`, each
//! component `k` has its share of the whitened covariance `S_k,i = W_i Sigma_k,i W_i^T` (the
//! shares sum to `I`) and
//!
//! ```text
//! r_k = sum_i tr(S_k,i (I - H_ii))          redundancy of component k (sum_k r_k = 3M - tr H)
//! lambda_k = sum_i v_i^T S_k,i v_i / r_k,    sigma_k^2 <- lambda_k sigma_k^2
//! ```
//!
//! repeated with re-fits until the factors are within 1 % of 1 (at most
//! [`VCE_ROUNDS`] rounds). A component with redundancy below [`MIN_REDUNDANCY`] cannot be
//! told from the other (its estimate would scatter by more than `sqrt(2 / r_k)`, 45 %): it is
//! "not estimable" and keeps its ratio to the other, and both take the overall factor
//! `sum v^T v / (3M - tr H)`. With 10 um tracker and 1 um encoder noise, the usual case, the
//! encoders hold about 1 % of the variance and are not estimable; the ratio kept is the
//! start's, `ENCODER_TO_TRACKER`.

use crate::model::{ErrorModel, ResidualKind};
use crate::simulate::Noise;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_data::Measurement;
use tau_kin::{Machine, Mat3, Vec3};

use super::IdentifyError;

/// Rounds of variance-component estimation at most.
pub const VCE_ROUNDS: usize = 6;

/// The least redundancy of an estimable variance component.
pub const MIN_REDUNDANCY: f64 = 10.0;

/// The encoder's standard deviation relative to the tracker's that the estimation starts
/// from (and keeps when the encoder component is not estimable): a tracker of 10 um and
/// encoders of 1 um.
pub const ENCODER_TO_TRACKER: f64 = 0.1;

/// The smallest standard deviation an estimate takes, metres (noise-free data would otherwise
/// give zero and an unusable weighting).
pub const MIN_SIGMA: f64 = 1e-12;

/// Where the noise of the weighting came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseSource {
    /// Stated by the user.
    Given,
    /// Estimated from the residuals.
    Estimated,
}

/// The noise used for the weighting, and how it was found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseEstimate {
    /// Given or estimated.
    pub source: NoiseSource,
    /// The tracker's standard deviation per axis, micrometres (isotropic noise; for a given
    /// distance-dependent tracker noise its value at the first measurement).
    pub tracker_sigma_um: f64,
    /// The encoders' standard deviation, micrometres.
    pub encoder_sigma_um: f64,
    /// Whether the encoder component was estimated (false: given, or not estimable and held
    /// at `ENCODER_TO_TRACKER` times the tracker's).
    pub encoder_estimated: bool,
    /// Redundancy of the tracker and encoder components at the estimate (`r_k`, see the module
    /// docs; none when given).
    pub redundancy: Option<[f64; 2]>,
    /// Rounds of estimation and re-fit (0 when given).
    pub rounds: usize,
}

/// The residuals and noise sensitivities of the measurements at parameters `x`.
pub(crate) struct Sensitivities {
    pub residuals: Vec<Vec3>,
    pub d_tracker: Vec<Mat3>,
    pub d_encoder: Vec<Mat3>,
}

/// Residuals and sensitivities of every measurement under `kin = model.apply(x)`; a
/// measurement the machine cannot explain is an error naming it.
pub(crate) fn sensitivities(
    model: &ErrorModel,
    kin: &Machine,
    x: &[f64],
    ms: &[Measurement],
    kind: ResidualKind,
) -> Result<Sensitivities, IdentifyError> {
    // In parallel, collected in order: the first measurement that fails is the error.
    let rows: Vec<Result<(Vec3, Mat3, Mat3), IdentifyError>> = ms
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let pj = model.residual_jacobian(kin, x, m, kind).map_err(|source| {
                IdentifyError::Measurement {
                    label: m.label(i),
                    source,
                }
            })?;
            Ok((pj.residual, pj.d_tracker, pj.d_encoder))
        })
        .collect();
    let mut s = Sensitivities {
        residuals: Vec::with_capacity(ms.len()),
        d_tracker: Vec::with_capacity(ms.len()),
        d_encoder: Vec::with_capacity(ms.len()),
    };
    for row in rows {
        let (r, dt, de) = row?;
        s.residuals.push(r);
        s.d_tracker.push(dt);
        s.d_encoder.push(de);
    }
    Ok(s)
}

/// The covariance of measurement `i`'s residual under `noise`, before its file weight.
fn covariance(noise: &Noise, m: &Measurement, dt: &Mat3, de: &Mat3) -> Mat3 {
    let st = noise.tracker_sigma_at(&m.tcp);
    dt * dt.transpose() * (st * st) + de * de.transpose() * noise.encoder_variance()
}

/// The weights `W_i` (see the module docs); `None`: the file's weights alone.
pub(crate) fn weights(
    s: &Sensitivities,
    ms: &[Measurement],
    noise: Option<&Noise>,
) -> Result<Vec<Mat3>, IdentifyError> {
    // In parallel, collected in order: the first degenerate measurement is the error.
    let ws: Vec<Result<Mat3, IdentifyError>> = ms
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let sw = m.weight.sqrt();
            let Some(noise) = noise else {
                return Ok(Mat3::identity() * sw);
            };
            let cov = covariance(noise, m, &s.d_tracker[i], &s.d_encoder[i]);
            let degenerate = || IdentifyError::DegenerateNoise {
                label: m.label(i),
                detail: format!(
                    "diagonal {:.3e}, {:.3e}, {:.3e}",
                    cov[(0, 0)],
                    cov[(1, 1)],
                    cov[(2, 2)]
                ),
            };
            let l = cov.cholesky().ok_or_else(degenerate)?.l();
            let inv = l.try_inverse().ok_or_else(degenerate)?;
            if !inv.iter().all(|v| v.is_finite()) {
                return Err(degenerate());
            }
            Ok(inv * sw)
        })
        .collect();
    ws.into_iter().collect()
}

/// One update of the variance components: the factors `lambda_k`, redundancies `r_k`, and
/// the new noise (see the module docs). `active` selects the measurements of the fit, in
/// the order of `hats`.
pub(crate) fn update(
    noise: &Noise,
    s: &Sensitivities,
    ms: &[Measurement],
    ws: &[Mat3],
    active: &[usize],
    whitened: &[Vec3],
    hats: &[Mat3],
) -> (Noise, [f64; 2], bool, [f64; 2]) {
    let st = noise.tracker_sigma_at(&Vec3::zeros()).max(MIN_SIGMA);
    let se = noise.encoder.sigma.max(MIN_SIGMA);
    let (mut num, mut red) = ([0.0; 2], [0.0; 2]);
    for (a, &i) in active.iter().enumerate() {
        let w = &ws[i];
        let wt = 1.0 / ms[i].weight;
        let shares = [
            w * s.d_tracker[i] * s.d_tracker[i].transpose() * w.transpose() * (st * st * wt),
            w * s.d_encoder[i] * s.d_encoder[i].transpose() * w.transpose() * (se * se * wt),
        ];
        let v = &whitened[a];
        let rest = Mat3::identity() - hats[a];
        for k in 0..2 {
            num[k] += (v.transpose() * shares[k] * v)[(0, 0)];
            red[k] += (shares[k] * rest).trace();
        }
    }
    let estimable = red[1] >= MIN_REDUNDANCY && red[0] >= MIN_REDUNDANCY;
    let lambda = if estimable {
        [num[0] / red[0], num[1] / red[1]]
    } else {
        let l = (num[0] + num[1]) / (red[0] + red[1]);
        [l, l]
    };
    let lambda = lambda.map(|l| if l.is_finite() && l > 0.0 { l } else { 1.0 });
    let next = Noise::isotropic(
        (st * lambda[0].sqrt()).max(MIN_SIGMA),
        (se * lambda[1].sqrt()).max(MIN_SIGMA),
    );
    (next, lambda, estimable, red)
}
