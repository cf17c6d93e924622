"""The scenario experiment sources (params/experiments/scenario_*.yaml) and their world files are what
nodes/scenarios/gen_params.py writes (its --check mode: nothing is written, each file is compared). The
expansion of every source into params/<name>.yaml is checked by coop_param_schema's own test."""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_scenario_sources_are_what_their_generator_writes():
    proc = subprocess.run([sys.executable, str(ROOT / "nodes/scenarios/gen_params.py"), "--check"],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "14 generated files match" in proc.stdout, proc.stdout
