"""validation/progress_replay.py replays a run's tracer exits through the two
discharge-end rules. The synthetic run is the C++ test's burst then trickle
(tests/engine/progress_estimate_test.cc): 90 of 110 tracers out in [100, 190) s,
then one every 20 s; at t = 400 s the engine's exponential rule predicts
400 + 100 / ln 1.5 * H(10) = 1122 s and the old linear rule 400 + 10 / 0.05 = 600 s."""
import json
import os
import subprocess
import sys

SOURCE = os.environ.get("HXDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
REPLAY = os.path.join(SOURCE, "validation", "progress_replay.py")


def test_burst_then_trickle(tmp_path):
    # Exit at t means "out" from the first observation at or after t: the C++ test's out(t).
    exits = [100.0 + i + 1 for i in range(90)] + [190.0 + 20 * (k + 1) for k in range(20)]
    summary = {"tracersTotal": "110", "stats": {"dischargePhysicalTime": 700.0},
               "tracers": [{"id": str(i), "time": t} for i, t in enumerate(exits)]}
    p = tmp_path / "summary.json"
    p.write_text(json.dumps(summary))
    out = subprocess.run([sys.executable, REPLAY, str(p), "--every", "1", "--rows", "100000", "--max-time", "4000"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    rows = {int(r.split()[0]): r.split() for r in out.stdout.splitlines()[2:]}
    t, inside, linear, exponential = rows[400]
    assert inside == "10"
    assert linear == "600"
    assert exponential == "1122"
    assert "110 of 110 tracers out" in out.stdout
