//! The clocking mode of the suite (protocol: "Modes").

/// Parameter `mode` of every stepped node: `lockstep` (step k is computed once all of its inputs are
/// there; deterministic) or `realtime` (the sim bridge steps on the wall clock; nothing waits).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Lockstep,
    Realtime,
}

impl Mode {
    /// Parses the parameter value; `Err` is the text every node reports for a bad `mode`.
    pub fn parse(s: &str) -> Result<Mode, String> {
        match s {
            "lockstep" => Ok(Mode::Lockstep),
            "realtime" => Ok(Mode::Realtime),
            o => Err(format!("mode must be 'lockstep' or 'realtime', got '{o}'")),
        }
    }

    /// The parameter value of this mode.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_modes_and_names_a_bad_one() {
        assert_eq!(Mode::parse("lockstep"), Ok(Mode::Lockstep));
        assert_eq!(Mode::parse("realtime"), Ok(Mode::Realtime));
        assert_eq!(
            Mode::parse("fast"),
            Err("mode must be 'lockstep' or 'realtime', got 'fast'".to_string())
        );
        assert_eq!(
            Mode::parse(""),
            Err("mode must be 'lockstep' or 'realtime', got ''".to_string())
        );
        for m in [Mode::Lockstep, Mode::Realtime] {
            assert_eq!(Mode::parse(m.as_str()), Ok(m));
        }
    }
}
