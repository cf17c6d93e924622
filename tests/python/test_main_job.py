"""The README's main job on a shortened trajectory: build, both runs in lockstep (team shape, side by
side, each on its own ROS domain), recording, analysis and report, checked with independent readers
(mcap-ros2-support): every message published is in the bag, topic by topic. With --seeds 2 (one seed
run of the hardware profile) and the sensitivity runs, so that the report's sections "Hardware profile
over seeds" and "Sensitivity" are made from real runs. COOP_MAIN_JOB_DOMAIN: the first ROS domain
(default 97; the runs take it and the next 8)."""
import json
import os
import pathlib
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_paper_experiment_short(tmp_path=None):
    out = pathlib.Path(tempfile.mkdtemp(prefix="coop_main_job_"))
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = os.environ.get("COOP_MAIN_JOB_DOMAIN", "97")
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    proc = subprocess.run(
        ["bash", str(ROOT / "launch_scripts/paper_experiment.sh"), "--duration", "3", "--seeds", "2",
         "--out", str(out)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    # a progress line per phase
    assert "[paper_experiment" in proc.stdout
    report = json.loads((out / "report.json").read_text())
    md = (out / "report.md").read_text()
    assert "2.16" in md and "1.34" in md, "report.md must quote the paper's numbers"
    for run in ("unbiased", "biased"):
        run_json = json.loads((out / run / f"{run}.json").read_text())
        assert run_json["run_name"] == run
        arms = run_json["arms"]
        assert [a["arm_id"] for a in arms] == [1, 2, 3, 4]
        for a in arms:
            f = a["internal_force"]
            # honest, finite, bounded numbers from a 3 s run
            assert 0.0 <= f["std_vector"] < 20.0, f
            assert f["max_norm"] < 50.0, f
        track = run_json["object_tracking"]
        assert track["samples"] > 1000
        assert track["max_m"] < 0.05, track
        pngs = list((out / run).rglob("*.png"))
        assert len(pngs) >= 4, pngs
        # the bag decodes with an independent reader
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory
        mcaps = list((out / run / "bag").glob("*.mcap"))
        assert len(mcaps) == 1
        counts = {}
        with open(mcaps[0], "rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            for _schema, channel, _msg, _decoded in reader.iter_decoded_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
        for topic in ("/arm1/wrench", "/arm4/wrench", "/arm1/joint_reference", "/object/pose"):
            assert counts.get(topic, 0) > 1000, (topic, counts)
        assert (out / run / "bag" / "metadata.yaml").exists()
        # lossless, checked: the publishers' own counts (the recorder component's summary) against
        # what the independent reader finds in the bag, topic by topic
        summary = json.loads((out / run / "logs" / "record_summary.json").read_text())
        assert summary["source"] == "container", summary["source"]
        assert summary["missing"] == 0, summary
        assert len(summary["topics"]) >= 30, [t["topic"] for t in summary["topics"]]
        for t in summary["topics"]:
            assert t["missing"] == 0 and t["published"] == t["in_bag"], t
            assert counts.get(t["topic"], 0) == t["published"], (t, counts.get(t["topic"]))
        assert set(counts) == {t["topic"] for t in summary["topics"]}, set(counts) ^ {t["topic"] for t in summary["topics"]}
        assert run_json["deployment"] == "team"
        assert run_json["completeness"]["missing"] == 0
        assert run_json["completeness"]["published"] == sum(counts.values())
        assert "0 missing" in (out / run / f"{run}.md").read_text()
    assert report is not None
    # the hardware profile over seeds (seed 1 = unbiased_hardware, seed 2) and its sensitivity
    assert "## Hardware profile over seeds" in md and "## Sensitivity" in md, md
    seeds = md.split("## Hardware profile over seeds", 1)[1].split("## Sensitivity", 1)[0]
    assert "Skipped" not in seeds, seeds
    assert "| 1 | `unbiased_hardware` |" in seeds and "| 2 | `unbiased_hardware_seed2` |" in seeds, seeds
    assert "1.08-4.32" in seeds and "0.67-2.68" in seeds, seeds
    sens = md.split("## Sensitivity", 1)[1].split("\n## ", 1)[0]
    assert "Skipped" not in sens, sens
    for part in ("wheels", "jr3", "seating", "jaw"):
        assert f"{part} off `unbiased_hardware_ideal_{part}`" in sens, sens
        assert f"Switching {part} off changes" in sens, sens
    assert [r["seed"] for r in report["seeds"]["rows"]] == [1, 2], report["seeds"]
    assert report["sensitivity"]["parts"] == ["wheels", "jr3", "seating", "jaw"]
    assert len(report["sensitivity"]["rows"]) == 4
    seed2 = json.loads((out / "unbiased_hardware_seed2" / "unbiased_hardware_seed2.json").read_text())
    assert seed2["source"]["world_seed"] == 2 and seed2["source"]["world_ideal"] == []
    ideal = json.loads((out / "unbiased_hardware_ideal_jr3" / "unbiased_hardware_ideal_jr3.json").read_text())
    assert ideal["source"]["world_ideal"] == ["jr3"] and ideal["source"]["world_seed"] == 1
