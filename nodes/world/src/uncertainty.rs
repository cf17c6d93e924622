//! Kinematic uncertainty (section II), injected rather than assumed away.
//!
//! The world runs on the TRUE parameters; the controller side may hold different ones:
//! - grasp parameters `(rho_hat, eta_hat)` (II-A): [`GraspEstimate`], with the paper's estimates and the
//!   biased run's `eta4_hat = (0.999, 0, 0, 0.0436)` (a 5 degree rotation about z) as data;
//! - arm geometry `theta_hat` (II-B): the computed-torque controller inside the world uses its own model,
//!   loaded from another URDF and/or with the link lengths scaled ([`perturb_link_lengths`]);
//! - encoder offsets: the measured joint positions are `q + offset` ([`ArmUncertainty::encoder_offset`]).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::errors::WorldError;
use crate::grasp::GraspGeometry;

/// Uncertainty of one arm as seen by its controllers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ArmUncertainty {
    /// Encoder offset per joint, rad: measured q = true q + offset (empty: none).
    pub encoder_offset: Vec<f64>,
    /// URDF of the controller-side (estimated) model; `None`: the arm's own URDF.
    pub controller_urdf: Option<PathBuf>,
    /// Scale of the distances between consecutive joints of the controller-side model (1: none).
    pub link_length_scale: Option<f64>,
}

impl ArmUncertainty {
    /// Link-length scale (1 when not set).
    pub fn scale(&self) -> f64 {
        self.link_length_scale.unwrap_or(1.0)
    }
    /// Offsets of the incremental encoders of robot 1's arm type (a few milliradians, the paper's
    /// "prone to kinematic uncertainties"); assumed values, the paper gives none.
    pub fn incremental_encoders(sign: f64) -> Self {
        Self {
            encoder_offset: vec![
                0.002 * sign,
                -0.0015,
                0.001 * sign,
                0.002,
                -0.001 * sign,
                0.0015,
                0.0,
            ],
            ..Default::default()
        }
    }
}

/// Grasp parameters an arm's controller believes in, `(rho_hat, eta_hat)`, serialisable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspEstimate {
    /// Estimated grasp point in the object frame, m.
    pub rho: [f64; 3],
    /// Estimated grasp orientation, (w, x, y, z).
    pub eta: [f64; 4],
}

impl GraspEstimate {
    /// As a [`GraspGeometry`].
    pub fn geometry(&self) -> GraspGeometry {
        GraspGeometry::new(self.rho, self.eta)
    }
}

/// The paper's grasp estimates (section IV-B; rho3 with the sign misprint corrected to -0.39).
pub fn paper_grasp_estimates() -> [GraspEstimate; 4] {
    [
        GraspEstimate {
            rho: [0.39, -0.24, 0.0],
            eta: [0.0, 0.0, 0.0, 1.0],
        },
        GraspEstimate {
            rho: [0.39, 0.24, 0.0],
            eta: [0.0, 0.0, 0.0, 1.0],
        },
        GraspEstimate {
            rho: [-0.39, -0.28, 0.0],
            eta: [1.0, 0.0, 0.0, 0.0],
        },
        GraspEstimate {
            rho: [-0.39, 0.28, 0.0],
            eta: [1.0, 0.0, 0.0, 0.0],
        },
    ]
}

/// The biased estimate of the paper's second run: eta4_hat = (0.999, 0, 0, 0.0436), 5 deg about z.
pub const PAPER_BIASED_ETA4: [f64; 4] = [0.999, 0.0, 0.0, 0.0436];

/// The paper's estimates of the biased run (grasp 4 rotated by 5 degrees about z).
pub fn paper_biased_grasp_estimates() -> [GraspEstimate; 4] {
    let mut g = paper_grasp_estimates();
    g[3].eta = PAPER_BIASED_ETA4;
    g
}

/// URDF text with the `<origin xyz>` of the named joints scaled by `scale` (the controller's belief of the
/// link lengths). Errors name the joint that was not found or has no origin.
pub fn perturb_link_lengths(
    xml: &str,
    joints: &[String],
    scale: f64,
    file: &str,
) -> Result<String, WorldError> {
    let mut out = xml.to_string();
    for name in joints {
        let key = format!("<joint name=\"{name}\"");
        let start = out.find(&key).ok_or_else(|| {
            WorldError::Config(format!(
                "{file}: joint '{name}' not found for link_length_scale"
            ))
        })?;
        let end = start
            + out[start..].find("</joint>").ok_or_else(|| {
                WorldError::Config(format!("{file}: joint '{name}' has no closing </joint>"))
            })?;
        let Some(o) = out[start..end].find("<origin") else {
            continue; // no origin: identity placement, nothing to scale
        };
        let o = start + o;
        let Some(x) = out[o..end].find("xyz=\"") else {
            continue;
        };
        let vs = o + x + 5;
        let ve = vs
            + out[vs..end].find('"').ok_or_else(|| {
                WorldError::Config(format!("{file}: joint '{name}': unterminated xyz"))
            })?;
        let mut vals = Vec::with_capacity(3);
        for tok in out[vs..ve].split_whitespace() {
            let v: f64 = tok.parse().map_err(|_| {
                WorldError::Config(format!("{file}: joint '{name}': bad xyz value '{tok}'"))
            })?;
            vals.push(v * scale);
        }
        if vals.len() != 3 {
            return Err(WorldError::Config(format!(
                "{file}: joint '{name}': xyz needs 3 values, got {}",
                vals.len()
            )));
        }
        let text = format!("{:e} {:e} {:e}", vals[0], vals[1], vals[2]);
        out.replace_range(vs..ve, &text);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn biased_eta4_is_five_degrees_about_z() {
        let g = paper_biased_grasp_estimates()[3].geometry();
        let (axis, angle) = g.eta.axis_angle().unwrap();
        assert!(
            (angle.to_degrees() - 5.0).abs() < 0.02,
            "{}",
            angle.to_degrees()
        );
        assert!((axis.into_inner() - nalgebra::Vector3::z()).norm() < 1e-12);
        // The unbiased estimates of arms 1-3 are unchanged.
        assert_eq!(
            paper_biased_grasp_estimates()[..3],
            paper_grasp_estimates()[..3]
        );
    }

    #[test]
    fn link_lengths_scaled_only_for_named_joints() {
        let xml = r#"<robot name="r"><joint name="a" type="revolute"><origin xyz="0 0 0.4" rpy="1 0 0"/></joint>
<joint name="b" type="fixed"><origin xyz="0.1 0.2 0.3"/></joint></robot>"#;
        let out = perturb_link_lengths(xml, &["a".to_string()], 1.01, "x.urdf").unwrap();
        assert!(out.contains("xyz=\"0e0 0e0 4.04e-1\""), "{out}");
        assert!(out.contains("xyz=\"0.1 0.2 0.3\""));
        assert!(out.contains("rpy=\"1 0 0\""));
        let err = perturb_link_lengths(xml, &["zz".to_string()], 1.0, "x.urdf").unwrap_err();
        assert!(err.to_string().contains("x.urdf: joint 'zz' not found"));
    }
}
