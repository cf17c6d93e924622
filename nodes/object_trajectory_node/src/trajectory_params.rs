//! The trajectory a parameter set describes: `kind` and its section (`figure_eight.*`, `line.*`,
//! `waypoints.*`, `arc.*`, `hold.*`) built into a `coop_control::trajectory` generator; errors name the
//! parameter and the reason.

use coop_control::trajectory::{
    FigureEight, Hold, RotatingArc, StraightLine, Trajectory, WaypointPath,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::parameters::Params;

fn num(n: &str, x: f64) -> Result<f64, String> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("parameter '{n}' must be a finite double, got {x}"))
    }
}

fn nums(n: &str, v: &[f64], len: Option<usize>) -> Result<Vec<f64>, String> {
    if v.iter().all(|x| x.is_finite()) && len.is_none_or(|l| v.len() == l) {
        Ok(v.to_vec())
    } else {
        Err(format!(
            "parameter '{n}' must be {} finite doubles, got {v:?}",
            len.map_or("a list of".to_string(), |l| l.to_string())
        ))
    }
}

/// The trajectory the parameters describe (errors name the parameter and the reason).
pub fn build_trajectory(s: &Params) -> Result<Box<dyn Trajectory + Send>, String> {
    let p0 = nums("start.position", &s.start.position, Some(3))?;
    let start = Isometry3::from_parts(
        Translation3::new(p0[0], p0[1], p0[2]),
        UnitQuaternion::identity(),
    );
    let kind = &s.kind;
    let e = |k: &str, r: coop_control::ControlError| format!("kind '{k}': {r}");
    match kind.as_str() {
        "figure_eight" => {
            let t = FigureEight::new(
                start,
                num("figure_eight.diameter", s.figure_eight.diameter)?,
                num("figure_eight.period", s.figure_eight.period)?,
                num("figure_eight.ramp", s.figure_eight.ramp)?,
            )
            .map_err(|r| e("figure_eight", r))?;
            Ok(Box::new(t))
        }
        "line" => {
            let d = Vector3::from_vec(nums("line.direction", &s.line.direction, Some(3))?);
            let len = num("line.length", s.line.length)?;
            if d.norm() < 1e-9 {
                return Err("parameter 'line.direction' must not be zero".into());
            }
            if len <= 0.0 {
                return Err(format!("parameter 'line.length' must be > 0, got {len}"));
            }
            let goal = Isometry3::from_parts(
                Translation3::from(start.translation.vector + d.normalize() * len),
                start.rotation,
            );
            let t = StraightLine::new(
                start,
                goal,
                num("line.speed", s.line.speed)?,
                num("line.accel", s.line.accel)?,
                1.0,
                1.0,
            )
            .map_err(|r| e("line", r))?;
            Ok(Box::new(t))
        }
        "waypoints" => {
            let pts = nums("waypoints.points", &s.waypoints.points, None)?;
            if pts.is_empty() || pts.len() % 3 != 0 {
                return Err(format!("parameter 'waypoints.points' must hold x y z triples (a multiple of 3 values, at least 3), got {}", pts.len()));
            }
            let v = num("waypoints.speed", s.waypoints.speed)?;
            if v <= 0.0 {
                return Err(format!("parameter 'waypoints.speed' must be > 0, got {v}"));
            }
            let mut prev = start.translation.vector;
            let mut wps = Vec::with_capacity(pts.len() / 3);
            for (i, c) in pts.chunks(3).enumerate() {
                let p = Vector3::new(c[0], c[1], c[2]);
                let dist = (p - prev).norm();
                if dist < 1e-9 {
                    return Err(format!(
                        "parameter 'waypoints.points': waypoint {i} repeats the previous point"
                    ));
                }
                // quintic timing: peak speed 1.875 dist / T = speed
                wps.push((
                    Isometry3::from_parts(Translation3::from(p), start.rotation),
                    1.875 * dist / v,
                ));
                prev = p;
            }
            Ok(Box::new(
                WaypointPath::new(start, &wps).map_err(|r| e("waypoints", r))?,
            ))
        }
        "arc" => {
            // a rotating arc (issue 9): the object turns about a vertical axis with its path
            let t = RotatingArc::new(
                start,
                num("arc.radius", s.arc.radius)?,
                num("arc.angle", s.arc.angle)?,
                num("arc.speed", s.arc.speed)?,
                num("arc.accel", s.arc.accel)?,
                num("arc.angular_speed", s.arc.angular_speed)?,
                num("arc.angular_accel", s.arc.angular_accel)?,
            )
            .map_err(|r| e("arc", r))?;
            Ok(Box::new(t))
        }
        "hold" => {
            // the object at rest (issue 9: pushes on the held object)
            let t = Hold::new(start, num("hold.duration", s.hold.duration)?)
                .map_err(|r| e("hold", r))?;
            Ok(Box::new(t))
        }
        o => Err(format!(
            "parameter 'kind' must be figure_eight, line, waypoints, arc or hold, got '{o}'"
        )),
    }
}
