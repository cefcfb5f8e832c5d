"""make test's run of a non-default scenario (issue 14): crossing_90, whose team is robots 2 and 5, both moving
(not 1-2 moving / 3-4 static), 20 s simulated through run_experiment: the scenario's check, the generated launch in
the results folder, exactly that team in the bag and metrics.json, both robots localized (EKF samples, landmark
detections; the accuracy bounds are the suite's acceptance checks, not this test's) and not stalled in the 15 s before
they meet. Wall time about 2-5 min on a loaded 2-core machine."""
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.normpath(os.path.join(HERE, "..", ".."))
RUN_EXPERIMENT = os.path.join(WS, "src", "agv_lab", "scripts", "run_experiment")
SIM_S = 20.0


def test_a_non_default_team_runs_end_to_end(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, RUN_EXPERIMENT, "--scenario", "crossing_90", "--duration", str(SIM_S),
                           "--out", str(out), "--wall-timeout", "400"], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, universal_newlines=True, timeout=480)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "finished: " in proc.stdout
    team = (out / "team.launch").read_text()
    assert 'value="2"/><arg name="moving" value="true"' in team and 'value="5"/><arg name="moving" value="true"' in team
    assert (out / "experiment.launch").is_file() and (out / "crossing_90.bag").is_file()
    metrics = json.loads((out / "metrics.json").read_text())
    assert sorted(metrics["robots"]) == ["robot2", "robot5"]
    for name, m in metrics["robots"].items():
        assert m["moving"] and m["ekf_samples"] > 0 and math.isfinite(m["ekf_rmse_xy_m"]), name
        assert m["stall_s"] == 0.0, (name, m["stall_intervals_s"])
        assert m["landmark_detections"] > 0, name
