//! What the link faults did: the counts of each subscription ([`LineReport`]), as a line of
//! text ([`summary_line`], printed at close) and as the JSON report ([`reports_json`]).

use std::io;

use serde::Serialize;
use serde_json::ser::{Formatter, Serializer};

use super::config::LinkFaultConfig;
use super::delay_line::LinkCounts;

/// The counts of one subscription, for the exit report.
#[derive(Debug, Clone, PartialEq)]
pub struct LineReport {
    pub topic: String,
    pub node: String,
    pub pattern: String,
    pub counts: LinkCounts,
    /// Still waiting when the container closed (lost with it).
    pub pending: u64,
}

/// One human-readable line of counts.
pub fn summary_line(r: &LineReport) -> String {
    let c = &r.counts;
    let pct = |n: u64| {
        if c.received == 0 {
            0.0
        } else {
            100.0 * n as f64 / c.received as f64
        }
    };
    format!(
        "{} -> {} (rule '{}'): received {}, dropped {} ({:.2} %), retransmitted {}, delayed {}, reordered {} ({:.2} %, {} by the hold bound), delivered {}, pending at exit {}",
        r.topic,
        r.node,
        r.pattern,
        c.received,
        c.dropped,
        pct(c.dropped),
        c.retransmitted,
        c.delayed,
        c.reordered,
        pct(c.reordered),
        c.reorder_timeouts,
        c.delivered,
        r.pending
    )
}

/// The report file's document: `{"pid", "seed", "rules": [...], "lines": [...]}`.
#[derive(Serialize)]
struct ReportDoc<'a> {
    pid: u32,
    seed: u64,
    rules: Vec<RuleDoc<'a>>,
    lines: Vec<LineDoc<'a>>,
}

/// One rule, durations in seconds.
#[derive(Serialize)]
struct RuleDoc<'a> {
    pattern: &'a str,
    loss: f64,
    delay_s: f64,
    jitter_s: f64,
    reorder: f64,
    hold_s: f64,
    retransmit_s: Option<f64>,
}

/// One subscription's counts.
#[derive(Serialize)]
struct LineDoc<'a> {
    topic: &'a str,
    node: &'a str,
    pattern: &'a str,
    received: u64,
    dropped: u64,
    retransmitted: u64,
    delayed: u64,
    reordered: u64,
    reorder_timeouts: u64,
    delivered: u64,
    pending: u64,
}

/// The report's layout: one line, `, ` between elements and `: ` after keys, numbers as Rust
/// prints them (`0.005`, `0`): the files the runtime has always written.
struct OneLine;

/// `, ` before every element or key but the first.
fn separator<W: ?Sized + io::Write>(w: &mut W, first: bool) -> io::Result<()> {
    if first {
        Ok(())
    } else {
        w.write_all(b", ")
    }
}

impl Formatter for OneLine {
    fn begin_array_value<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        separator(w, first)
    }

    fn begin_object_key<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        separator(w, first)
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn write_f64<W: ?Sized + io::Write>(&mut self, w: &mut W, value: f64) -> io::Result<()> {
        write!(w, "{value}")
    }
}

/// The counts as JSON: `{"pid", "seed", "rules": [...], "lines": [...]}`, one line.
pub fn reports_json(cfg: &LinkFaultConfig, reports: &[LineReport]) -> String {
    let doc = ReportDoc {
        pid: std::process::id(),
        seed: cfg.seed,
        rules: cfg
            .rules
            .iter()
            .map(|r| RuleDoc {
                pattern: &r.pattern,
                loss: r.spec.loss,
                delay_s: r.spec.delay.as_secs_f64(),
                jitter_s: r.spec.jitter.as_secs_f64(),
                reorder: r.spec.reorder,
                hold_s: r.spec.hold.as_secs_f64(),
                retransmit_s: r.spec.retransmit.map(|d| d.as_secs_f64()),
            })
            .collect(),
        lines: reports
            .iter()
            .map(|r| LineDoc {
                topic: &r.topic,
                node: &r.node,
                pattern: &r.pattern,
                received: r.counts.received,
                dropped: r.counts.dropped,
                retransmitted: r.counts.retransmitted,
                delayed: r.counts.delayed,
                reordered: r.counts.reordered,
                reorder_timeouts: r.counts.reorder_timeouts,
                delivered: r.counts.delivered,
                pending: r.pending,
            })
            .collect(),
    };
    let mut out = Vec::with_capacity(256);
    doc.serialize(&mut Serializer::with_formatter(&mut out, OneLine))
        .expect("a report serializes (plain fields, writing to memory)");
    out.push(b'\n');
    String::from_utf8(out).expect("serde_json writes UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_report_is_parseable() {
        let cfg = LinkFaultConfig::parse("/object/*:loss=0.05,delay=5ms").unwrap();
        let r = LineReport {
            topic: "/object/desired_twist".into(),
            node: "/arm1/arm".into(),
            pattern: "/object/*".into(),
            counts: LinkCounts {
                received: 100,
                dropped: 5,
                retransmitted: 0,
                delayed: 95,
                reordered: 0,
                reorder_timeouts: 0,
                delivered: 94,
            },
            pending: 1,
        };
        let v: serde_json::Value =
            serde_json::from_str(&reports_json(&cfg, std::slice::from_ref(&r))).unwrap();
        assert_eq!(v["lines"][0]["dropped"], 5);
        assert_eq!(v["lines"][0]["node"], "/arm1/arm");
        assert_eq!(v["rules"][0]["delay_s"], 0.005);
        assert!(summary_line(&r).contains("dropped 5 (5.00 %)"));
    }

    #[test]
    fn json_report_keeps_its_layout() {
        // the bytes the runtime wrote before it used serde: one line, ", " and ": ", numbers as
        // Rust prints them (0, not 0.0), strings escaped
        let cfg = LinkFaultConfig::parse(
            "/object/*:loss=0.05,delay=5ms;/arm1/wrench:reorder=1%,jitter=1500us,retransmit=0.1s;seed=7",
        )
        .unwrap();
        let line = |node: &str, received: u64| LineReport {
            topic: "/object/desired_twist".into(),
            node: node.into(),
            pattern: "/object/*".into(),
            counts: LinkCounts {
                received,
                dropped: 5,
                retransmitted: 0,
                delayed: 95,
                reordered: 0,
                reorder_timeouts: 0,
                delivered: 94,
            },
            pending: 1,
        };
        let expected = format!(
            concat!(
                r#"{{"pid": {}, "seed": 7, "rules": ["#,
                r#"{{"pattern": "/object/*", "loss": 0.05, "delay_s": 0.005, "jitter_s": 0, "reorder": 0, "hold_s": 0.015, "retransmit_s": null}}, "#,
                r#"{{"pattern": "/arm1/wrench", "loss": 0, "delay_s": 0, "jitter_s": 0.0015, "reorder": 0.01, "hold_s": 0.0115, "retransmit_s": 0.1}}], "#,
                r#""lines": [{{"topic": "/object/desired_twist", "node": "/arm1/arm", "pattern": "/object/*", "received": 100, "dropped": 5, "retransmitted": 0, "delayed": 95, "reordered": 0, "reorder_timeouts": 0, "delivered": 94, "pending": 1}}, "#,
                r#"{{"topic": "/object/desired_twist", "node": "/a\"b\\c", "pattern": "/object/*", "received": 18446744073709551615, "dropped": 5, "retransmitted": 0, "delayed": 95, "reordered": 0, "reorder_timeouts": 0, "delivered": 94, "pending": 1}}]}}"#,
                "\n"
            ),
            std::process::id()
        );
        let got = reports_json(&cfg, &[line("/arm1/arm", 100), line("/a\"b\\c", u64::MAX)]);
        assert_eq!(got, expected);
        assert_eq!(
            reports_json(&LinkFaultConfig::default(), &[]),
            format!(
                "{{\"pid\": {}, \"seed\": 1, \"rules\": [], \"lines\": []}}\n",
                std::process::id()
            )
        );
    }
}
