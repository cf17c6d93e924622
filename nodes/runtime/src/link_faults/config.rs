//! The fault specification: `COOP_LINK_FAULTS` parsed into rules (a topic glob and its
//! [`LinkFaultSpec`]) and the seed.

use std::time::Duration;

use super::{ENV_RULES, ENV_SEED};

/// Extra time a reordered message waits for its successor beyond delay + jitter (default `hold`).
const DEFAULT_HOLD_MARGIN: Duration = Duration::from_millis(10);

/// A malformed fault specification: which entry and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("link fault entry '{entry}': {reason}")]
pub struct LinkFaultError {
    pub entry: String,
    pub reason: String,
}

/// What one rule does to each message of the topics it matches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkFaultSpec {
    /// Probability of a drop, in [0, 1].
    pub loss: f64,
    /// Fixed delay.
    pub delay: Duration,
    /// Upper bound of the uniform extra delay.
    pub jitter: Duration,
    /// Probability that a message is swapped with its successor, in [0, 1].
    pub reorder: f64,
    /// Longest wait of a reordered message for its successor.
    pub hold: Duration,
    /// A lost message is resent after this instead of being dropped (reliable-link model).
    pub retransmit: Option<Duration>,
}

impl Default for LinkFaultSpec {
    fn default() -> Self {
        LinkFaultSpec {
            loss: 0.0,
            delay: Duration::ZERO,
            jitter: Duration::ZERO,
            reorder: 0.0,
            hold: DEFAULT_HOLD_MARGIN,
            retransmit: None,
        }
    }
}

/// A topic glob and its faults.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFaultRule {
    pub pattern: String,
    pub spec: LinkFaultSpec,
}

/// Every rule of a process and the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFaultConfig {
    pub seed: u64,
    pub rules: Vec<LinkFaultRule>,
}

impl Default for LinkFaultConfig {
    fn default() -> Self {
        LinkFaultConfig {
            seed: 1,
            rules: vec![],
        }
    }
}

/// A duration with its unit: `5ms`, `500us`, `0.005s`, `2000ns`.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let s = s.trim();
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix("us") {
        (n, 1e-6)
    } else if let Some(n) = s.strip_suffix("ns") {
        (n, 1e-9)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else {
        return Err(format!(
            "'{s}' has no unit (expected e.g. 5ms, 500us, 0.005s, 2000ns)"
        ));
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number with a unit"))?;
    if !v.is_finite() || v < 0.0 || v * scale > 3600.0 {
        return Err(format!("'{s}' must be between 0 and 1 h"));
    }
    Ok(Duration::from_secs_f64(v * scale))
}

/// A probability: `0.05` or `5%`.
pub fn parse_probability(s: &str) -> Result<f64, String> {
    let s = s.trim();
    let (num, scale) = match s.strip_suffix('%') {
        Some(n) => (n, 0.01),
        None => (s, 1.0),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a probability (0.05 or 5%)"))?;
    let p = v * scale;
    if !(0.0..=1.0).contains(&p) {
        return Err(format!("'{s}' is outside [0, 1]"));
    }
    Ok(p)
}

impl LinkFaultConfig {
    /// Parses the `COOP_LINK_FAULTS` syntax (see the module doc). Empty text: no rules.
    pub fn parse(text: &str) -> Result<LinkFaultConfig, LinkFaultError> {
        let mut cfg = LinkFaultConfig::default();
        for entry in text.split(';').map(str::trim).filter(|e| !e.is_empty()) {
            let err = |reason: String| LinkFaultError {
                entry: entry.to_string(),
                reason,
            };
            if let Some(v) = entry.strip_prefix("seed=") {
                cfg.seed = v
                    .trim()
                    .parse()
                    .map_err(|_| err(format!("seed '{v}' is not an unsigned integer")))?;
                continue;
            }
            let (pattern, kvs) = entry
                .split_once(':')
                .ok_or_else(|| err("expected TOPIC_GLOB:key=value,... or seed=N".into()))?;
            let pattern = pattern.trim();
            if !pattern.starts_with('/') && !pattern.starts_with('*') {
                return Err(err(format!(
                    "topic glob '{pattern}' must be an absolute topic name (start with / or *)"
                )));
            }
            let mut spec = LinkFaultSpec::default();
            let mut hold = None;
            let mut any = false;
            for kv in kvs.split(',').map(str::trim).filter(|k| !k.is_empty()) {
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| err(format!("'{kv}' is not key=value")))?;
                let v = v.trim();
                let bad = |r: String| err(format!("{}: {r}", k.trim()));
                match k.trim() {
                    "loss" => spec.loss = parse_probability(v).map_err(bad)?,
                    "reorder" => spec.reorder = parse_probability(v).map_err(bad)?,
                    "delay" => spec.delay = parse_duration(v).map_err(bad)?,
                    "jitter" => spec.jitter = parse_duration(v).map_err(bad)?,
                    "hold" => hold = Some(parse_duration(v).map_err(bad)?),
                    "retransmit" => spec.retransmit = Some(parse_duration(v).map_err(bad)?),
                    other => {
                        return Err(err(format!(
                        "unknown key '{other}' (expected loss, delay, jitter, reorder, hold, retransmit)"
                    )))
                    }
                }
                any = true;
            }
            if !any {
                return Err(err("no faults given (loss, delay, jitter, reorder)".into()));
            }
            spec.hold = hold.unwrap_or(spec.delay + spec.jitter + DEFAULT_HOLD_MARGIN);
            cfg.rules.push(LinkFaultRule {
                pattern: pattern.to_string(),
                spec,
            });
        }
        Ok(cfg)
    }

    /// From `COOP_LINK_FAULTS` (and `COOP_LINK_FAULTS_SEED`); `None` when unset or empty.
    pub fn from_env() -> Result<Option<LinkFaultConfig>, crate::RuntimeError> {
        let text = std::env::var(ENV_RULES).unwrap_or_default();
        if text.trim().is_empty() {
            return Ok(None);
        }
        let env_err = |var: &'static str, value: String, reason: String| crate::RuntimeError::Env {
            var,
            value,
            reason,
        };
        let seed_entry = text.split(';').any(|e| e.trim_start().starts_with("seed="));
        let mut cfg = LinkFaultConfig::parse(&text)
            .map_err(|e| env_err(ENV_RULES, text.clone(), e.to_string()))?;
        if !seed_entry {
            if let Ok(s) = std::env::var(ENV_SEED) {
                if !s.trim().is_empty() {
                    cfg.seed = s.trim().parse().map_err(|_| {
                        env_err(ENV_SEED, s.clone(), "expected an unsigned integer".into())
                    })?;
                }
            }
        }
        Ok(Some(cfg))
    }

    /// The first rule whose glob matches `topic`.
    pub fn rule_for(&self, topic: &str) -> Option<&LinkFaultRule> {
        self.rules.iter().find(|r| glob_match(&r.pattern, topic))
    }
}

/// `*` matches any run of characters (`/` included), `?` one character.
pub fn glob_match(pattern: &str, text: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let t: Vec<char> = text.chars().collect();
    let (mut pi, mut ti) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while ti < t.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == t[ti]) {
            pi += 1;
            ti += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi, ti));
            pi += 1;
        } else if let Some((sp, st)) = star {
            pi = sp + 1;
            ti = st + 1;
            star = Some((sp, st + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|c| *c == '*')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn parses_the_documented_syntax() {
        let c = LinkFaultConfig::parse(
            "/object/*:loss=0.05,delay=5ms; /arm1/wrench:loss=1%,delay=2ms,jitter=500us,reorder=0.1,hold=30ms;seed=7",
        )
        .unwrap();
        assert_eq!(c.seed, 7);
        assert_eq!(c.rules.len(), 2);
        assert_eq!(c.rules[0].pattern, "/object/*");
        assert_eq!(c.rules[0].spec.loss, 0.05);
        assert_eq!(c.rules[0].spec.delay, ms(5));
        assert_eq!(c.rules[0].spec.jitter, Duration::ZERO);
        assert_eq!(
            c.rules[0].spec.hold,
            ms(15),
            "default hold = delay + jitter + 10 ms"
        );
        let s = c.rules[1].spec;
        assert!((s.loss - 0.01).abs() < 1e-15);
        assert_eq!(s.jitter, Duration::from_micros(500));
        assert_eq!(s.reorder, 0.1);
        assert_eq!(s.hold, ms(30));
        assert_eq!(
            LinkFaultConfig::parse("/a:delay=0.25s").unwrap().rules[0]
                .spec
                .delay,
            ms(250)
        );
        assert_eq!(LinkFaultConfig::parse("  ").unwrap().rules.len(), 0);
    }

    #[test]
    fn refuses_bad_entries_naming_them() {
        for (text, needle) in [
            ("/a:loss=1.5", "outside [0, 1]"),
            ("/a:loss=abc", "not a probability"),
            ("/a:delay=5", "no unit"),
            ("/a:delay=-5ms", "between 0 and 1 h"),
            ("/a:drop=0.1", "unknown key 'drop'"),
            ("/a:loss", "not key=value"),
            ("/a:", "no faults given"),
            ("object/x:loss=0.1", "absolute topic name"),
            ("/a loss=0.1", "expected TOPIC_GLOB"),
            ("seed=-3", "not an unsigned integer"),
        ] {
            let e = LinkFaultConfig::parse(text).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(needle), "{text}: {msg}");
            assert!(msg.contains("link fault entry"), "{msg}");
        }
    }

    #[test]
    fn globs() {
        assert!(glob_match("/object/*", "/object/desired_twist"));
        assert!(glob_match("/object/*", "/object/"));
        assert!(!glob_match("/object/*", "/objects/x"));
        assert!(glob_match("*/wrench", "/arm1/wrench"));
        assert!(glob_match("/arm?/wrench", "/arm3/wrench"));
        assert!(!glob_match("/arm?/wrench", "/arm12/wrench"));
        assert!(glob_match("/*/joint_*", "/arm1/joint_states"));
        assert!(glob_match("*", "/tf"));
        assert!(!glob_match("/tf", "/tf_static"));
        assert!(glob_match("/a*b*c", "/aXbYbZc"));
        let c = LinkFaultConfig::parse("/object/pose:loss=0.5;/object/*:loss=0.1").unwrap();
        assert_eq!(
            c.rule_for("/object/pose").unwrap().spec.loss,
            0.5,
            "first rule wins"
        );
        assert_eq!(c.rule_for("/object/desired_pose").unwrap().spec.loss, 0.1);
        assert!(c.rule_for("/clock").is_none());
    }
}
