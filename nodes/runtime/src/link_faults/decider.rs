//! The fate of each message: [`Decider`] draws a [`Verdict`] (lost, resent, delay, swapped)
//! per message from the rule's spec and the subscription's own seeded random stream.

use std::time::Duration;

use super::config::LinkFaultSpec;

/// SplitMix64: small, fast, reproducible; good enough for fault draws.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The seed of one subscription's stream.
pub fn stream_seed(seed: u64, topic: &str, node: &str) -> u64 {
    let mut m = SplitMix64::new(seed ^ fnv1a(topic) ^ fnv1a(node).rotate_left(29));
    m.next_u64()
}

/// The fate of one message, drawn before it is scheduled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Dropped for good.
    pub lost: bool,
    /// Lost and resent (`retransmit`): its delay includes the resend time.
    pub retransmitted: bool,
    /// Fixed delay + this message's jitter (+ the resend time).
    pub delay: Duration,
    pub reorder: bool,
}

/// Draws a verdict per message from a spec and a seeded stream (three draws per message, always,
/// so that the streams stay aligned whatever the spec).
#[derive(Debug, Clone)]
pub struct Decider {
    spec: LinkFaultSpec,
    rng: SplitMix64,
}

impl Decider {
    pub fn new(spec: LinkFaultSpec, stream_seed: u64) -> Self {
        Decider {
            spec,
            rng: SplitMix64::new(stream_seed),
        }
    }
    pub fn spec(&self) -> &LinkFaultSpec {
        &self.spec
    }
    pub fn decide(&mut self) -> Verdict {
        let (u_loss, u_jit, u_re) = (
            self.rng.next_f64(),
            self.rng.next_f64(),
            self.rng.next_f64(),
        );
        let lost = u_loss < self.spec.loss;
        let delay = self.spec.delay + self.spec.jitter.mul_f64(u_jit);
        match (lost, self.spec.retransmit) {
            (true, Some(r)) => Verdict {
                lost: false,
                retransmitted: true,
                delay: delay + r,
                reorder: false,
            },
            _ => Verdict {
                lost,
                retransmitted: false,
                delay,
                reorder: u_re < self.spec.reorder,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn decider_rates_match_the_spec_and_streams_are_reproducible() {
        let spec = LinkFaultSpec {
            loss: 0.05,
            delay: ms(5),
            jitter: ms(2),
            reorder: 0.02,
            hold: ms(17),
            retransmit: None,
        };
        let seed = stream_seed(1, "/object/desired_twist", "/arm1/arm");
        let mut d = Decider::new(spec, seed);
        let n = 200_000;
        let (mut lost, mut re) = (0u64, 0u64);
        let (mut dmin, mut dmax, mut dsum) = (Duration::MAX, Duration::ZERO, 0.0);
        let first: Vec<Verdict> = (0..50).map(|_| d.decide()).collect();
        for _ in 0..n {
            let v = d.decide();
            lost += v.lost as u64;
            re += v.reorder as u64;
            dmin = dmin.min(v.delay);
            dmax = dmax.max(v.delay);
            dsum += v.delay.as_secs_f64();
        }
        // binomial: sigma = sqrt(n p (1-p)) ~ 97 for p = 0.05; 5 sigma
        assert!(
            (lost as f64 - 0.05 * n as f64).abs() < 5.0 * 97.5,
            "lost {lost}"
        );
        assert!(
            (re as f64 - 0.02 * n as f64).abs() < 5.0 * 62.6,
            "reordered {re}"
        );
        assert!(dmin >= ms(5) && dmax <= ms(7), "{dmin:?} {dmax:?}");
        assert!(
            (dsum / n as f64 - 0.006).abs() < 2e-5,
            "mean delay {}",
            dsum / n as f64
        );
        // same seed, same stream; another node or topic, another stream
        let mut again = Decider::new(spec, seed);
        let second: Vec<Verdict> = (0..50).map(|_| again.decide()).collect();
        assert_eq!(first, second);
        let mut other = Decider::new(spec, stream_seed(1, "/object/desired_twist", "/arm2/arm"));
        let third: Vec<Verdict> = (0..50).map(|_| other.decide()).collect();
        assert_ne!(first, third);
        assert_ne!(seed, stream_seed(2, "/object/desired_twist", "/arm1/arm"));
    }
}
