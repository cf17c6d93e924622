//! Frame names (ARCHITECTURE.md, Conventions).

pub const WORLD: &str = "world";
pub const OBJECT: &str = "object";

/// `platformK`: x forward, z up.
pub fn platform(platform: &str) -> String {
    platform.to_string()
}
/// `armI_base`: the arm's mount on the torso.
pub fn arm_base(arm: &str) -> String {
    format!("{arm}_base")
}
/// `armI_flange`
pub fn arm_flange(arm: &str) -> String {
    format!("{arm}_flange")
}
/// `armI_ft_sensor`: the frame the wrist wrench is expressed in.
pub fn arm_ft_sensor(arm: &str) -> String {
    format!("{arm}_ft_sensor")
}
/// `armI_ee`: the grasp (tool centre point) frame of the arm.
pub fn arm_ee(arm: &str) -> String {
    format!("{arm}_ee")
}
/// `graspI`: the grasp frame on the object, (rho_i, eta_i).
pub fn grasp(arm_index: usize) -> String {
    format!("grasp{arm_index}")
}
