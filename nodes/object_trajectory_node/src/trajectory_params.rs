//! The trajectory a parameter set describes: `kind` and its section (`figure_eight.*`, `line.*`,
//! `waypoints.*`, `arc.*`, `hold.*`) built into a `coop_control::trajectory` generator; errors name the
//! parameter and the reason.

use coop_control::trajectory::{
    FigureEight, Hold, RotatingArc, StraightLine, Trajectory, WaypointPath,
};
use coop_runtime::params::{ParamStore, ParamValue, ParamView};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Parameter values from the validator's view or the committed store.
pub trait Source {
    fn value(&self, n: &str) -> Option<ParamValue>;
}
impl Source for ParamView<'_> {
    fn value(&self, n: &str) -> Option<ParamValue> {
        self.get(n).cloned()
    }
}
impl Source for ParamStore {
    fn value(&self, n: &str) -> Option<ParamValue> {
        self.get(n)
    }
}

fn num(s: &dyn Source, n: &str) -> Result<f64, String> {
    match s.value(n) {
        Some(ParamValue::Double(x)) if x.is_finite() => Ok(x),
        o => Err(format!(
            "parameter '{n}' must be a finite double, got {o:?}"
        )),
    }
}

fn nums(s: &dyn Source, n: &str, len: Option<usize>) -> Result<Vec<f64>, String> {
    match s.value(n) {
        Some(ParamValue::DoubleArray(v))
            if v.iter().all(|x| x.is_finite()) && len.is_none_or(|l| v.len() == l) =>
        {
            Ok(v)
        }
        o => Err(format!(
            "parameter '{n}' must be {} finite doubles, got {o:?}",
            len.map_or("a list of".to_string(), |l| l.to_string())
        )),
    }
}

fn string(s: &dyn Source, n: &str) -> String {
    match s.value(n) {
        Some(ParamValue::String(v)) => v,
        _ => String::new(),
    }
}

/// The trajectory the parameters describe (errors name the parameter and the reason).
pub fn build_trajectory(s: &dyn Source) -> Result<Box<dyn Trajectory + Send>, String> {
    let p0 = nums(s, "start.position", Some(3))?;
    let start = Isometry3::from_parts(
        Translation3::new(p0[0], p0[1], p0[2]),
        UnitQuaternion::identity(),
    );
    let kind = string(s, "kind");
    let e = |k: &str, r: coop_control::ControlError| format!("kind '{k}': {r}");
    match kind.as_str() {
        "figure_eight" => {
            let t = FigureEight::new(
                start,
                num(s, "figure_eight.diameter")?,
                num(s, "figure_eight.period")?,
                num(s, "figure_eight.ramp")?,
            )
            .map_err(|r| e("figure_eight", r))?;
            Ok(Box::new(t))
        }
        "line" => {
            let d = Vector3::from_vec(nums(s, "line.direction", Some(3))?);
            let len = num(s, "line.length")?;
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
                num(s, "line.speed")?,
                num(s, "line.accel")?,
                1.0,
                1.0,
            )
            .map_err(|r| e("line", r))?;
            Ok(Box::new(t))
        }
        "waypoints" => {
            let pts = nums(s, "waypoints.points", None)?;
            if pts.is_empty() || pts.len() % 3 != 0 {
                return Err(format!("parameter 'waypoints.points' must hold x y z triples (a multiple of 3 values, at least 3), got {}", pts.len()));
            }
            let v = num(s, "waypoints.speed")?;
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
                num(s, "arc.radius")?,
                num(s, "arc.angle")?,
                num(s, "arc.speed")?,
                num(s, "arc.accel")?,
                num(s, "arc.angular_speed")?,
                num(s, "arc.angular_accel")?,
            )
            .map_err(|r| e("arc", r))?;
            Ok(Box::new(t))
        }
        "hold" => {
            // the object at rest (issue 9: pushes on the held object)
            let t = Hold::new(start, num(s, "hold.duration")?).map_err(|r| e("hold", r))?;
            Ok(Box::new(t))
        }
        o => Err(format!(
            "parameter 'kind' must be figure_eight, line, waypoints, arc or hold, got '{o}'"
        )),
    }
}
