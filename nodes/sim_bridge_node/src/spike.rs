//! Fault injection: a force spike on one arm's measured wrench (`fault_injection.wrench_spike.*`), the
//! third fault of the safe-stop tests beside a late arm and a stalled process: a struck or glitching F/T
//! sensor. Only the published measurement changes; the world's true forces (the oracle the tests judge a
//! stop by) are untouched. Timed from the trajectory start t_s, so it hits a moving team in either mode.

use crate::parameters::Params;

/// One scheduled spike.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchSpike {
    /// The arm's index in `team.arms`.
    pub arm: usize,
    /// Begin after t_s, s.
    pub start: f64,
    /// Length, s.
    pub duration: f64,
    /// Added to the measured force (sensor frame), N.
    pub force: [f64; 3],
    /// The steps [from, to) once the start step is known.
    window: Option<(u64, u64)>,
}

impl WrenchSpike {
    /// The spike the parameters ask for (`None` when `arm` is empty), or why they are wrong.
    pub fn from_params(p: &Params) -> Result<Option<WrenchSpike>, String> {
        let s = &p.fault_injection.wrench_spike;
        if s.arm.is_empty() {
            return Ok(None);
        }
        let arm = p
            .team
            .arms
            .iter()
            .position(|a| *a == s.arm)
            .ok_or_else(|| {
                format!(
                    "fault_injection.wrench_spike.arm '{}' is not one of team.arms {:?}",
                    s.arm, p.team.arms
                )
            })?;
        let force: [f64; 3] = s.force.as_slice().try_into().map_err(|_| {
            format!(
                "fault_injection.wrench_spike.force must have 3 values (fx, fy, fz), got {}",
                s.force.len()
            )
        })?;
        if force.iter().any(|f| !f.is_finite()) {
            return Err("fault_injection.wrench_spike.force must be finite".into());
        }
        Ok(Some(WrenchSpike::new(arm, s.start, s.duration, force)))
    }

    /// The trajectory starts at step `ks` (steps of `ts` seconds): the spike's window is fixed.
    pub fn on_start(&mut self, ks: u64, ts: f64) {
        let from = ks + (self.start / ts).round() as u64;
        let to = from + ((self.duration / ts).round() as u64).max(1);
        self.window = Some((from, to));
    }

    /// The force to add to arm `arm`'s measurement at step `k`, if the spike is on.
    ///
    /// ```
    /// use coop_sim_bridge_node::spike::WrenchSpike;
    /// let mut s = WrenchSpike::new(1, 0.5, 0.02, [100.0, 0.0, 0.0]);
    /// assert_eq!(s.force_at(1, 600), None); // before the start is known
    /// s.on_start(100, 0.001);
    /// assert_eq!(s.force_at(1, 599), None);
    /// assert_eq!(s.force_at(1, 600), Some(&[100.0, 0.0, 0.0]));
    /// assert_eq!(s.force_at(0, 600), None); // another arm
    /// assert_eq!(s.force_at(1, 619), Some(&[100.0, 0.0, 0.0]));
    /// assert_eq!(s.force_at(1, 620), None);
    /// ```
    pub fn force_at(&self, arm: usize, k: u64) -> Option<&[f64; 3]> {
        match self.window {
            Some((from, to)) if arm == self.arm && (from..to).contains(&k) => Some(&self.force),
            _ => None,
        }
    }

    /// A spike of `force` on arm index `arm`, `start` s after t_s for `duration` s.
    pub fn new(arm: usize, start: f64, duration: f64, force: [f64; 3]) -> WrenchSpike {
        WrenchSpike {
            arm,
            start,
            duration,
            force,
            window: None,
        }
    }
}
