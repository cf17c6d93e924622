//! The colours of the markers: an internal force from green (0 N) over yellow (half of the display
//! maximum) to red (the maximum and above), one colour per team state, and the fixed colours of the
//! object outline and the two paths.

use coop_msgs::msg::TeamStatus;
use coop_msgs::std_msgs::ColorRGBA;

/// The object frame's outline.
pub const OUTLINE: ColorRGBA = ColorRGBA::new(0.75, 0.75, 0.8, 1.0);
/// The desired object path x_obj,d.
pub const DESIRED_PATH: ColorRGBA = ColorRGBA::new(0.25, 0.5, 1.0, 1.0);
/// The actual object path.
pub const ACTUAL_PATH: ColorRGBA = ColorRGBA::new(1.0, 0.5, 0.0, 1.0);

/// WAITING: grey.
pub const WAITING: ColorRGBA = ColorRGBA::new(0.6, 0.6, 0.6, 1.0);
/// RUNNING: green.
pub const RUNNING: ColorRGBA = ColorRGBA::new(0.2, 0.8, 0.2, 1.0);
/// HOLDING: amber.
pub const HOLDING: ColorRGBA = ColorRGBA::new(1.0, 0.75, 0.0, 1.0);
/// STOPPED: red.
pub const STOPPED: ColorRGBA = ColorRGBA::new(0.9, 0.1, 0.1, 1.0);
/// A state this node does not know: white.
pub const UNKNOWN: ColorRGBA = ColorRGBA::new(1.0, 1.0, 1.0, 1.0);

/// The colour of an internal force of magnitude `force` (N): green at 0, yellow at `max / 2`, red at
/// `max` and above, linear in between; opaque. A non-positive `max` draws every force red.
pub fn force_color(force: f64, max: f64) -> ColorRGBA {
    let s = if max > 0.0 {
        (force / max).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let (r, g) = if s <= 0.5 {
        (2.0 * s, 1.0)
    } else {
        (1.0, 2.0 * (1.0 - s))
    };
    ColorRGBA::new(r as f32, g as f32, 0.0, 1.0)
}

/// The colour of a team state (`coop_msgs/msg/TeamStatus` constants).
pub fn state_color(state: u8) -> ColorRGBA {
    match state {
        TeamStatus::WAITING => WAITING,
        TeamStatus::RUNNING => RUNNING,
        TeamStatus::HOLDING => HOLDING,
        TeamStatus::STOPPED => STOPPED,
        _ => UNKNOWN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgb(c: &ColorRGBA) -> (f32, f32, f32, f32) {
        (c.r, c.g, c.b, c.a)
    }

    #[test]
    fn green_at_zero_yellow_at_half_red_at_and_above_the_maximum() {
        assert_eq!(rgb(&force_color(0.0, 40.0)), (0.0, 1.0, 0.0, 1.0));
        assert_eq!(rgb(&force_color(20.0, 40.0)), (1.0, 1.0, 0.0, 1.0));
        assert_eq!(rgb(&force_color(40.0, 40.0)), (1.0, 0.0, 0.0, 1.0));
        assert_eq!(rgb(&force_color(400.0, 40.0)), (1.0, 0.0, 0.0, 1.0));
    }

    #[test]
    fn linear_between_the_three() {
        // a quarter: half way from green to yellow; three quarters: half way from yellow to red
        assert_eq!(rgb(&force_color(10.0, 40.0)), (0.5, 1.0, 0.0, 1.0));
        assert_eq!(rgb(&force_color(30.0, 40.0)), (1.0, 0.5, 0.0, 1.0));
        // below zero (not a magnitude) clamps to green
        assert_eq!(rgb(&force_color(-5.0, 40.0)), (0.0, 1.0, 0.0, 1.0));
    }

    #[test]
    fn every_state_has_its_colour() {
        assert_eq!(state_color(TeamStatus::WAITING), WAITING);
        assert_eq!(state_color(TeamStatus::RUNNING), RUNNING);
        assert_eq!(state_color(TeamStatus::HOLDING), HOLDING);
        assert_eq!(state_color(TeamStatus::STOPPED), STOPPED);
        assert_eq!(state_color(200), UNKNOWN);
        let all = [WAITING, RUNNING, HOLDING, STOPPED, UNKNOWN];
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert_ne!(a, b, "two states share a colour");
            }
        }
    }
}
