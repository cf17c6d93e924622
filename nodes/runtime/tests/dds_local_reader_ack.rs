//! A reliable writer whose topic its own participant also reads still completes its acknowledgements
//! (third_party/rustdds/PATCHED.md, seventh change): the same-participant reader gets its samples in memory
//! and never ACKNACKs, so before the patch the writer counted it as behind forever (`wait_for_acknowledgments`
//! never succeeded, HEARTBEATs at the fast period to every remote reader for good).
//! Two participants on loopback, rustdds directly (no ROS layer): participant A has the writer and a reader
//! of the same topic, participant B a reader. ROS_DOMAIN_ID 84 (fixed, this test only).

use std::time::{Duration, Instant};

#[path = "rustdds_direct/mod.rs"]
mod rustdds_direct;

use rustdds_direct::{participant, reader, reliable, topic, writer, Sample};

const DOMAIN: u16 = 84;
const TOPIC: &str = "coop_test_local_ack";

#[test]
fn a_writer_read_by_its_own_participant_completes_its_acknowledgements() {
    let (a, b) = (participant(DOMAIN), participant(DOMAIN));
    let qos = reliable();
    let (topic_a, topic_b) = (topic(&a, TOPIC, &qos), topic(&b, TOPIC, &qos));
    let writer = writer(&a, &topic_a, &qos);
    // The same-participant reader: matched by the writer, served in memory, never acknowledging.
    let _local = reader(&a, &topic_a, &qos);
    let mut remote = reader(&b, &topic_b, &qos);

    // Matching: number -1 until B has one (a loaded machine: up to 60 s).
    let t0 = Instant::now();
    let mut matched = false;
    while !matched && t0.elapsed() < Duration::from_secs(60) {
        writer.write(Sample { n: -1 }, None).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        while let Ok(Some(_)) = remote.take_next_sample() {
            matched = true;
        }
    }
    assert!(matched, "B's reader did not match A's writer within 60 s");

    for n in 0..20 {
        writer.write(Sample { n }, None).unwrap();
    }
    let mut got = vec![];
    let end = Instant::now() + Duration::from_secs(30);
    while got.len() < 20 && Instant::now() < end {
        match remote.take_next_sample() {
            Ok(Some(s)) => {
                let v = s.into_value();
                if v.n >= 0 {
                    got.push(v.n);
                }
            }
            _ => std::thread::sleep(Duration::from_millis(5)),
        }
    }
    assert_eq!(
        got,
        (0..20).collect::<Vec<_>>(),
        "B's reader got every sample"
    );
    // B acknowledges at the writer's next periodic HEARTBEAT (100 ms while B is behind): well within 10 s.
    let t_ack = Instant::now();
    let acked = writer.wait_for_acknowledgments(Duration::from_secs(10));
    assert!(
        matches!(acked, Ok(true)),
        "{acked:?}: every remote reader has every sample, so the acknowledgements complete (waited {:.2} s); \
         the same-participant reader must not hold them",
        t_ack.elapsed().as_secs_f64()
    );
}
