//! The internal-force limit, judged on the live internal wrench (24) that `coop_internal_wrench_node`
//! computes from the wrist sensors and the controllers' grasp estimates (`/object/internal_wrench`): what a
//! real team can measure, not the simulator's truth. `|f_int|` above `internal_force_limit` or `|mu_int|`
//! above `internal_torque_limit` at any arm stops the team; a limit <= 0 turns its check off.

/// One arm's internal wrench magnitudes of a step: (|f_int| N, |mu_int| N m).
pub type Magnitudes = (f64, f64);

/// The limits and the peaks seen (per arm, by position in the message).
#[derive(Debug, Clone, Default)]
pub struct ForceLimit {
    pub force_limit: f64,
    pub torque_limit: f64,
    /// Largest |f_int| of each arm seen so far (for the summary).
    pub peak_force: Vec<f64>,
}

impl ForceLimit {
    pub fn new(force_limit: f64, torque_limit: f64, arms: usize) -> ForceLimit {
        ForceLimit {
            force_limit,
            torque_limit,
            peak_force: vec![0.0; arms],
        }
    }

    /// Whether either limit is on (a limit <= 0 is off).
    pub fn is_on(&self) -> bool {
        self.force_limit > 0.0 || self.torque_limit > 0.0
    }

    /// Checks one step's magnitudes (arm order). `Some((arm, reason))` for the first arm over a limit, and
    /// every arm over a limit in `over` (cleared first). Non-finite values count as over the limit.
    ///
    /// ```
    /// use coop_supervisor_node::force_limit::ForceLimit;
    /// let mut l = ForceLimit::new(40.0, 15.0, 2);
    /// let mut over = vec![];
    /// assert!(l.check(&[(3.0, 0.1), (39.9, 1.0)], &mut over).is_none());
    /// let (arm, why) = l.check(&[(3.0, 0.1), (40.5, 1.0)], &mut over).unwrap();
    /// assert_eq!((arm, over.as_slice()), (1, &[1][..]));
    /// assert_eq!(why, "|f_int| = 40.50 N > internal_force_limit 40 N");
    /// ```
    pub fn check(&mut self, arms: &[Magnitudes], over: &mut Vec<usize>) -> Option<(usize, String)> {
        over.clear();
        let mut first = None;
        for (i, &(f, t)) in arms.iter().enumerate() {
            if let Some(p) = self.peak_force.get_mut(i) {
                *p = p.max(f);
            }
            let why = if self.force_limit > 0.0 && (f > self.force_limit || f.is_nan()) {
                Some(format!(
                    "|f_int| = {f:.2} N > internal_force_limit {} N",
                    self.force_limit
                ))
            } else if self.torque_limit > 0.0 && (t > self.torque_limit || t.is_nan()) {
                Some(format!(
                    "|mu_int| = {t:.3} N m > internal_torque_limit {} N m",
                    self.torque_limit
                ))
            } else {
                None
            };
            if let Some(w) = why {
                over.push(i);
                if first.is_none() {
                    first = Some((i, w));
                }
            }
        }
        first
    }
}
