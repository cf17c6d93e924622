//! Sensor -> end-effector offsets from the URDF chain of an arm (`sensor_link` -> `tip_link`).

use nalgebra::Isometry3;

use super::{OffsetSource, TeamParams};
use crate::errors::AnalysisError;

impl TeamParams {
    /// Fills the sensor -> end-effector offsets from the URDF where the parameters name the
    /// URDF and both links and no explicit offset is given.
    pub fn resolve_offsets_from_urdf(&mut self) -> Result<(), AnalysisError> {
        for a in &mut self.arms {
            if a.sensor_in_ee.is_some() {
                continue;
            }
            let (Some(urdf), Some(root), Some(tip), Some(sensor)) =
                (&a.urdf, &a.root_link, &a.tip_link, &a.sensor_link)
            else {
                continue;
            };
            let model = coop_model::Model::from_urdf_chain(urdf, root, tip).map_err(|e| {
                AnalysisError::params(urdf, format!("arm {}", a.name), e.to_string())
            })?;
            a.sensor_in_ee = Some(fixed_offset(&model, sensor, tip).map_err(|r| {
                AnalysisError::params(urdf, format!("arm {} sensor_link/tip_link", a.name), r)
            })?);
            a.offset_source = OffsetSource::Urdf;
        }
        Ok(())
    }
}

/// `T_tip<-sensor` for two frames rigidly attached to the same body of a model.
pub fn fixed_offset(
    model: &coop_model::Model,
    sensor: &str,
    tip: &str,
) -> Result<Isometry3<f64>, String> {
    let fs = model
        .frame_id(sensor)
        .ok_or_else(|| format!("no link `{sensor}` in the chain"))?;
    let ft = model
        .frame_id(tip)
        .ok_or_else(|| format!("no link `{tip}` in the chain"))?;
    let (s, t) = (&model.frames()[fs], &model.frames()[ft]);
    if s.parent != t.parent {
        return Err(format!(
            "`{sensor}` and `{tip}` are not on the same rigid body (a joint moves between them)"
        ));
    }
    Ok(t.placement.to_isometry().inverse() * s.placement.to_isometry())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::path::Path;

    #[test]
    fn urdf_offset_of_the_suite_arms() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../urdf/robot2.urdf");
        let model = coop_model::Model::from_urdf_chain(&root, "base_link", "left_lwr_ee").unwrap();
        let t = fixed_offset(&model, "left_lwr_ft_sensor", "left_lwr_ee").unwrap();
        // flange->sensor (0,0,0.015), flange->ee (0,0,0.15) rotated -90 deg about y:
        // sensor origin in the ee frame: R_y(-90)^T (0,0,-0.135) = (-0.135, 0, 0) (behind the
        // tool centre point along the approach axis x of the ee frame)
        assert!(
            (t.translation.vector - Vector3::new(-0.135, 0.0, 0.0)).norm() < 1e-12,
            "{t}"
        );
        assert!((t.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
