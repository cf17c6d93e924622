//! The arm node's inputs, parsed and checked: a joint state mapped by name onto the model's joint order
//! ([`parse_joint_state`]), the wrist wrench ([`parse_wrench`]) and a twist (the desired object twist, the
//! platform's compensation: [`parse_twist`]) as 6-vectors, refused when not finite. What a refused input
//! counts, and which step it belongs to, is `crate::protocol`.

use coop_msgs::geometry_msgs::{TwistStamped, WrenchStamped};
use coop_msgs::sensor_msgs::JointState;
use nalgebra::Vector6;

use crate::kinematics::ARM_DOF;

/// Maps a JointState onto the model's joint order. `Err` names the problem.
pub fn parse_joint_state(
    m: &JointState,
    names: &[String],
    q: &mut [f64; ARM_DOF],
) -> Result<(), JointStateProblem> {
    if m.position.len() != m.name.len() || m.name.len() != ARM_DOF {
        return Err(JointStateProblem::Length);
    }
    for (j, want) in names.iter().enumerate() {
        let i = if m.name[j] == *want {
            j
        } else {
            match m.name.iter().position(|n| n == want) {
                Some(i) => i,
                None => return Err(JointStateProblem::Names),
            }
        };
        q[j] = m.position[i];
    }
    if q.iter().any(|x| !x.is_finite()) {
        return Err(JointStateProblem::NonFinite);
    }
    Ok(())
}

/// What is wrong with a joint state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointStateProblem {
    Length,
    Names,
    NonFinite,
}

/// The wrench `(force; torque)` of a wrench message (sensor frame); `None` if a value is not finite.
pub fn parse_wrench(m: &WrenchStamped) -> Option<Vector6<f64>> {
    let (f, t) = (&m.wrench.force, &m.wrench.torque);
    let w = Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z);
    w.iter().all(|x| x.is_finite()).then_some(w)
}

/// The twist `(linear; angular)` of a twist message; `None` if a value is not finite.
pub fn parse_twist(m: &TwistStamped) -> Option<Vector6<f64>> {
    let (l, a) = (&m.twist.linear, &m.twist.angular);
    let v = Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z);
    v.iter().all(|x| x.is_finite()).then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        (1..=7).map(|i| format!("j{i}")).collect()
    }

    fn js(names: &[&str], pos: &[f64]) -> JointState {
        JointState {
            name: names.iter().map(|s| s.to_string()).collect(),
            position: pos.to_vec(),
            ..Default::default()
        }
    }

    #[test]
    fn joint_states_are_mapped_by_name_and_checked() {
        let n = names();
        let mut q = [0.0; ARM_DOF];
        let order = ["j1", "j2", "j3", "j4", "j5", "j6", "j7"];
        parse_joint_state(
            &js(&order, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]),
            &n,
            &mut q,
        )
        .unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let shuffled = ["j7", "j1", "j2", "j3", "j4", "j5", "j6"];
        parse_joint_state(
            &js(&shuffled, &[7.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
            &n,
            &mut q,
        )
        .unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        assert_eq!(
            parse_joint_state(&js(&order[..6], &[0.0; 6]), &n, &mut q),
            Err(JointStateProblem::Length)
        );
        assert_eq!(
            parse_joint_state(&js(&order, &[0.0; 6]), &n, &mut q),
            Err(JointStateProblem::Length)
        );
        let unknown = ["j1", "j2", "x", "j4", "j5", "j6", "j7"];
        assert_eq!(
            parse_joint_state(&js(&unknown, &[0.0; 7]), &n, &mut q),
            Err(JointStateProblem::Names)
        );
        let mut bad = [0.0; 7];
        bad[4] = f64::INFINITY;
        assert_eq!(
            parse_joint_state(&js(&order, &bad), &n, &mut q),
            Err(JointStateProblem::NonFinite)
        );
    }

    #[test]
    fn non_finite_wrenches_and_twists_are_refused() {
        let mut w = WrenchStamped::default();
        w.wrench.force.z = -7.8;
        w.wrench.torque.x = 0.01;
        assert_eq!(
            parse_wrench(&w),
            Some(Vector6::new(0.0, 0.0, -7.8, 0.01, 0.0, 0.0))
        );
        w.wrench.torque.y = f64::NAN;
        assert_eq!(parse_wrench(&w), None);
        let mut t = TwistStamped::default();
        t.twist.linear.x = 0.1;
        t.twist.angular.z = -0.2;
        assert_eq!(
            parse_twist(&t),
            Some(Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, -0.2))
        );
        t.twist.linear.y = f64::INFINITY;
        assert_eq!(parse_twist(&t), None);
    }
}
