//! Thermal softening laws of solid joints: the factor s(T̄) that multiplies a
//! joint's stiffnesses and rupture forces at the mean temperature T̄ = ½(T_i +
//! T_j) of its two particles (docs/coupling.md "Mechanical unit"). Every law
//! is normalised so that s(T_ref) = 1: the joints are as set up at the
//! reference temperature.

use crate::error::SetupError;

/// T_ref and P(T_ref) of a law (P = 1 for the linear law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    t_ref: f64,
    p_ref: f64,
}

/// A law with its normalisation at T_ref, made once per run
/// ([`SofteningLaw::normalised`]) for the joints to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct Normalised {
    pub law: SofteningLaw,
    pub reference: Reference,
}

impl Normalised {
    /// s at `t` ([`SofteningLaw::at`]).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.law.at(t, self.reference)
    }
}

/// One joint law's softening.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum SofteningLaw {
    /// s = clamp((T_s − T̄)/(T_s − T_ref), 0, 1): linear from T_ref to T_s;
    /// a joint reaching s = 0 is broken.
    Linear { temperature: f64 },
    /// The glass transition of a polymer (Gibson et al., J. Compos. Mater. 40
    /// (2006) 639; Mouritz & Gibson, *Fire Properties of Polymer Composite
    /// Materials*, Springer 2006, eq. 8.1): P(T) = (1 + r)/2 − (1 − r)/2 ·
    /// tanh((T − T_k)/w), s = P(T̄)/P(T_ref); r = P_rubbery/P_glassy ∈ [0, 1),
    /// T_k the transition's midpoint, w its width (1/φ of the source).
    Tanh {
        temperature: f64,
        width: f64,
        residual: f64,
    },
    /// A measured curve: P through the points (T_k, P_k), T increasing,
    /// linear between them and extrapolated linearly beyond the ends;
    /// s = P(T̄)/P(T_ref). A temperature where s < 0 stops the run
    /// ([`SofteningLaw::factor`] is then negative, and
    /// `MechanicalSolver::set_temperatures` refuses it).
    Table { points: Vec<(f64, f64)> },
}

impl SofteningLaw {
    /// s at the mean joint temperature `t`, for the reference `t_ref`
    /// (negative only for a [`SofteningLaw::Table`] extrapolated below zero).
    pub fn factor(&self, t: f64, t_ref: f64) -> f64 {
        self.at(t, self.reference(t_ref))
    }

    /// The law with its normalisation at `t_ref`.
    pub fn normalised(&self, t_ref: f64) -> Normalised {
        Normalised {
            law: self.clone(),
            reference: self.reference(t_ref),
        }
    }

    /// The law normalised at `t_ref` once, for evaluating many joints.
    pub fn reference(&self, t_ref: f64) -> Reference {
        Reference {
            t_ref,
            p_ref: self.property(t_ref),
        }
    }

    /// s at `t`, [`Self::factor`] with the normalisation of [`Self::reference`].
    #[inline]
    pub fn at(&self, t: f64, r: Reference) -> f64 {
        match self {
            SofteningLaw::Linear { temperature } => {
                ((temperature - t) / (temperature - r.t_ref)).clamp(0.0, 1.0)
            }
            SofteningLaw::Tanh { .. } | SofteningLaw::Table { .. } => self.property(t) / r.p_ref,
        }
    }

    /// Whether the law can give s < 0 (a table extrapolated downward).
    pub fn can_go_negative(&self) -> bool {
        matches!(self, SofteningLaw::Table { .. })
    }

    /// P(T) of the tanh and table laws (1 for the linear one).
    fn property(&self, t: f64) -> f64 {
        match self {
            SofteningLaw::Linear { .. } => 1.0,
            SofteningLaw::Tanh {
                temperature,
                width,
                residual,
            } => {
                0.5 * (1.0 + residual) - 0.5 * (1.0 - residual) * ((t - temperature) / width).tanh()
            }
            SofteningLaw::Table { points } => {
                let k = points
                    .windows(2)
                    .position(|w| t < w[1].0)
                    .unwrap_or(points.len() - 2);
                let ((t0, p0), (t1, p1)) = (points[k], points[k + 1]);
                p0 + (p1 - p0) * (t - t0) / (t1 - t0)
            }
        }
    }

    /// Checks the law's parameters; `key` names it in the message.
    pub fn validate(&self, key: &str, t_ref: f64) -> Result<(), SetupError> {
        let bad = |why: String| Err(SetupError::invalid(key.to_string(), why));
        match self {
            SofteningLaw::Linear { temperature } => {
                if !(temperature.is_finite() && *temperature > t_ref) {
                    return bad(format!(
                        "the softening temperature must be finite and above T_ref = {t_ref}, got {temperature}"
                    ));
                }
            }
            SofteningLaw::Tanh {
                temperature,
                width,
                residual,
            } => {
                if !temperature.is_finite() {
                    return bad(format!(
                        "the transition temperature must be finite, got {temperature}"
                    ));
                }
                if !(width.is_finite() && *width > 0.0) {
                    return bad(format!(
                        "the transition width must be finite and > 0, got {width}"
                    ));
                }
                if !(0.0..1.0).contains(residual) {
                    return bad(format!("the residual must lie in [0, 1), got {residual}"));
                }
            }
            SofteningLaw::Table { points } => {
                if points.len() < 2 {
                    return bad(format!("needs at least two points, got {}", points.len()));
                }
                if points
                    .iter()
                    .any(|(t, p)| !(t.is_finite() && p.is_finite()))
                {
                    return bad("every point must be finite".into());
                }
                if let Some(w) = points.windows(2).find(|w| w[1].0 <= w[0].0) {
                    return bad(format!(
                        "the temperatures must increase, got {} after {}",
                        w[1].0, w[0].0
                    ));
                }
                let p = self.property(t_ref);
                if p <= 0.0 {
                    return bad(format!(
                        "the curve must be > 0 at T_ref = {t_ref} K (s is P(T)/P(T_ref)), got {p}"
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_law_is_one_at_the_reference() {
        let t_ref = 293.15;
        let laws = [
            SofteningLaw::Linear { temperature: 500.0 },
            SofteningLaw::Tanh {
                temperature: 453.15,
                width: 20.0,
                residual: 0.02,
            },
            SofteningLaw::Table {
                points: vec![(273.15, 4.0), (400.0, 3.5), (460.0, 0.5)],
            },
        ];
        for law in &laws {
            assert!(law.validate("k", t_ref).is_ok());
            assert!((law.factor(t_ref, t_ref) - 1.0).abs() < 1e-15, "{law:?}");
        }
    }

    #[test]
    fn the_tanh_law_falls_to_its_residual() {
        let (t_ref, r) = (293.15, 0.02);
        let law = SofteningLaw::Tanh {
            temperature: 453.15,
            width: 20.0,
            residual: r,
        };
        let p_ref = 0.5 * (1.0 + r) - 0.5 * (1.0 - r) * ((t_ref - 453.15) / 20.0_f64).tanh();
        // at the midpoint P = (1 + r)/2
        let mid = law.factor(453.15, t_ref);
        assert!((mid - 0.5 * (1.0 + r) / p_ref).abs() < 1e-14);
        // far above: r / P(T_ref)
        assert!((law.factor(800.0, t_ref) - r / p_ref).abs() < 1e-12);
        // monotone
        let s: Vec<f64> = (0..50)
            .map(|k| law.factor(300.0 + 10.0 * k as f64, t_ref))
            .collect();
        assert!(s.windows(2).all(|w| w[1] <= w[0]));
    }

    #[test]
    fn a_table_interpolates_and_extrapolates_linearly() {
        let law = SofteningLaw::Table {
            points: vec![(300.0, 4.0), (400.0, 2.0), (450.0, 1.0)],
        };
        let t_ref = 300.0;
        assert!((law.factor(350.0, t_ref) - 0.75).abs() < 1e-15);
        assert!((law.factor(425.0, t_ref) - 0.375).abs() < 1e-15);
        // beyond the last point the last segment goes on: P(475) = 0.5, P(500) = 0
        assert!((law.factor(475.0, t_ref) - 0.125).abs() < 1e-15);
        assert!(law.factor(520.0, t_ref) < 0.0 && law.can_go_negative());
        // below the first: P(250) = 5
        assert!((law.factor(250.0, t_ref) - 1.25).abs() < 1e-15);
    }

    #[test]
    fn bad_laws_are_refused_with_their_limit() {
        let t_ref = 293.15;
        let msg = |l: SofteningLaw| l.validate("law", t_ref).unwrap_err().to_string();
        assert!(msg(SofteningLaw::Linear { temperature: 250.0 }).contains("above T_ref"));
        assert!(
            msg(SofteningLaw::Tanh {
                temperature: 450.0,
                width: 0.0,
                residual: 0.1
            })
            .contains("width must be finite and > 0")
        );
        assert!(
            msg(SofteningLaw::Tanh {
                temperature: 450.0,
                width: 10.0,
                residual: 1.0
            })
            .contains("[0, 1)")
        );
        assert!(
            msg(SofteningLaw::Table {
                points: vec![(300.0, 1.0), (300.0, 0.5)]
            })
            .contains("must increase")
        );
        assert!(
            msg(SofteningLaw::Table {
                points: vec![(200.0, 1.0), (250.0, 0.0)]
            })
            .contains("must be > 0 at T_ref")
        );
    }
}
