//! The thesis model: a geometry read in an angle reading, with the lengths the model uses and
//! the terms of its IK that are computed once.

use super::geometry::aux_triangle;
use super::{AngleReading, ModelTerms, ThesisGeometry};
use crate::KinError;

/// The thesis model: geometry, angle reading and the derived constants L4, L5.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisModel {
    geometry: ThesisGeometry,
    lengths: [f64; 3],
    l4: f64,
    terms: ModelTerms,
}

impl ThesisModel {
    /// A model of `geometry` read with `angles`.
    pub fn new(geometry: ThesisGeometry, angles: AngleReading) -> Result<ThesisModel, KinError> {
        geometry.validate()?;
        let (l4, l5sq) = aux_triangle(geometry.dp[2], geometry.ep_z);
        Ok(ThesisModel {
            lengths: geometry.model_lengths(),
            l4,
            terms: ModelTerms::new(&geometry, angles, l4, l5sq.sqrt()),
            geometry,
        })
    }

    /// The thesis geometry in the given reading.
    pub fn thesis(angles: AngleReading) -> ThesisModel {
        ThesisModel::new(ThesisGeometry::thesis(), angles).expect("thesis geometry is valid")
    }

    /// The geometry.
    pub fn geometry(&self) -> &ThesisGeometry {
        &self.geometry
    }

    /// The angle reading.
    pub fn angles(&self) -> AngleReading {
        self.terms.angles()
    }

    /// The lengths the model uses, `[L1, L2_1, L3_1]`, metres.
    pub fn lengths(&self) -> [f64; 3] {
        self.lengths
    }

    /// The same model with other `[L1, L2_1, L3_1]` (the thesis's three error parameters).
    /// The lengths are not validated here: a non-positive length makes every pose unreachable.
    pub fn with_lengths(&self, lengths: [f64; 3]) -> ThesisModel {
        let mut m = self.clone();
        m.lengths = lengths;
        m.geometry.l1 = lengths[0];
        m.geometry.l2_1 = lengths[1];
        m.geometry.l3_1 = lengths[2];
        m
    }

    /// `L4` and `L5` of Eq. 3.21-3.22, metres.
    pub fn auxiliary_triangle(&self) -> (f64, f64) {
        (self.l4, self.terms.l5())
    }

    /// The terms of the IK that depend on neither the pose nor the lengths (the same for
    /// every [`Self::with_lengths`]).
    pub fn terms(&self) -> &ModelTerms {
        &self.terms
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auxiliary_triangle_is_the_closed_form() {
        // Dp.z = Ep.z = -0.065: L4 = 0.065 sqrt(3)/2, L5 = 0.065/2.
        let m = ThesisModel::thesis(AngleReading::Radians);
        let (l4, l5) = m.auxiliary_triangle();
        assert!((l4 - 0.065 * 3f64.sqrt() / 2.0).abs() < 1e-15);
        assert!((l5 - 0.0325).abs() < 1e-15);
    }
}
