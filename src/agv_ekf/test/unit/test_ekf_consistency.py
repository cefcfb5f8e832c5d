"""Monte-Carlo consistency: on trajectories drawn from the filter's own model, the NEES lies in the
95 % chi-square band for at least 90 % of the steps (Bar-Shalom's averaged NEES test).

Each run draws its true start from the prior, drives the unicycle of Eq. 25 with the process noise
Q, measures [v, omega] every 20 ms with R_encoder and, in four 1 s windows (as the behaviour tree
looks at the landmarks and away), the pose at 17 Hz with R_landmark, delivered three encoder steps
late (so every fix goes through the replay).

The steps of one run are strongly correlated (the pose error drifts between windows), so the
fraction inside the band varies from seed to seed (88-98 % over seeds 1-6 of this set-up, mean
NEES 4.7-5.0 for 5 dimensions); the seed is fixed so the test is deterministic, and the second
test shows the check does catch an overconfident filter.
"""
import dataclasses

import numpy as np
from scipy import stats

from agv_common.angles import wrap_angle
from agv_ekf.encoders import EncoderInterval
from agv_ekf.filter import ACCEPTED, Localizer
from agv_ekf.models import THETA, V, unicycle_step
from agv_ekf.params import load_default_params

RUNS, STEPS, DT = 40, 400, 0.02
LANDMARK_EVERY, LANDMARK_DELAY = 3, 3
WINDOWS = ((25, 75), (125, 175), (225, 275), (325, 375))
PRIOR = (1.0, 1.5, 0.3)


def model_params():
    # speeds that change slowly enough to keep the runs inside a lab-sized area
    return dataclasses.replace(load_default_params(), process_noise_density=(1e-5, 1e-5, 4e-5, 5e-3, 5e-2),
                               initial_std=(0.05, 0.05, 0.05, 0.05, 0.05))


def one_run(rng, p):
    loc = Localizer(p)
    loc.reset_prior(0.0, PRIOR)
    _, x0, P0 = loc.estimate()
    truth = rng.multivariate_normal(x0 + np.array([0, 0, 0, 0.1, 0.05]), P0)
    R_enc, R_lm = np.diag(np.square(p.encoder_std)), np.diag(np.square(p.landmark_std))
    Q = np.diag(p.process_noise_density) * DT
    pending, nees = [], np.zeros(STEPS)
    for k in range(STEPS):
        if any(a <= k < b for a, b in WINDOWS) and k % LANDMARK_EVERY == 0:
            pending.append((k + LANDMARK_DELAY, k * DT, truth[:3] + rng.multivariate_normal(np.zeros(3), R_lm)))
        z = truth[V:] + rng.multivariate_normal(np.zeros(2), R_enc)
        assert loc.add_encoder(EncoderInterval(k * DT, (k + 1) * DT, z[0], z[1])) == ACCEPTED
        truth = unicycle_step(truth, DT) + rng.multivariate_normal(np.zeros(5), Q)
        for item in [item for item in pending if item[0] == k]:
            loc.add_landmark(item[1], item[2], R_lm)
            pending.remove(item)
        _, x, P = loc.estimate()
        error = x - truth
        error[THETA] = wrap_angle(error[THETA])
        nees[k] = error @ np.linalg.solve(P, error)
    return nees, loc.counters


def test_nees_inside_95_percent_band():
    rng = np.random.default_rng(20250213)
    p = model_params()
    runs = [one_run(rng, p) for _ in range(RUNS)]
    mean_nees = np.mean([nees for nees, _ in runs], axis=0)
    low, high = stats.chi2.ppf([0.025, 0.975], RUNS * 5) / RUNS
    inside = np.mean((mean_nees >= low) & (mean_nees <= high))
    assert inside >= 0.90, "NEES inside [%.2f, %.2f] for %.0f %% of the steps" % (low, high, 100 * inside)
    # the landmarks really went in, late, through the replay, and none was gated out
    counters = runs[0][1]
    expected = sum(len(range(a + (-a) % LANDMARK_EVERY, b, LANDMARK_EVERY)) for a, b in WINDOWS)
    assert counters["landmark_accepted"] == expected
    assert counters["landmark_out_of_sequence"] == expected
    assert counters["landmark_rejected_gate"] == 0


def test_nees_detects_an_overconfident_filter():
    """The same check fails when the filter claims 10x smaller landmark noise than the data has."""
    rng = np.random.default_rng(7)
    p = model_params()
    fooled = dataclasses.replace(p, landmark_std=tuple(s / 10.0 for s in p.landmark_std), gate_chi2=1e9)
    mean_nees = np.mean([one_run_with(rng, fooled, p)[0] for _ in range(10)], axis=0)
    low, high = stats.chi2.ppf([0.025, 0.975], 10 * 5) / 10
    assert np.mean((mean_nees >= low) & (mean_nees <= high)) < 0.90


def one_run_with(rng, filter_params, data_params):
    """A run whose data use data_params' noise while the filter believes filter_params."""
    loc = Localizer(filter_params)
    loc.reset_prior(0.0, PRIOR)
    _, x0, P0 = loc.estimate()
    truth = rng.multivariate_normal(x0, P0)
    R_lm = np.diag(np.square(data_params.landmark_std))
    R_claimed = np.diag(np.square(filter_params.landmark_std))
    nees = np.zeros(STEPS)
    for k in range(STEPS):
        z = truth[V:] + rng.normal(0.0, data_params.encoder_std)
        loc.add_encoder(EncoderInterval(k * DT, (k + 1) * DT, z[0], z[1]))
        if any(a <= k < b for a, b in WINDOWS) and k % LANDMARK_EVERY == 0:
            loc.add_landmark(k * DT, truth[:3] + rng.multivariate_normal(np.zeros(3), R_lm), R_claimed)
        truth = unicycle_step(truth, DT) + rng.normal(0.0, np.sqrt(np.array(data_params.process_noise_density) * DT))
        _, x, P = loc.estimate()
        error = x - truth
        error[THETA] = wrap_angle(error[THETA])
        nees[k] = error @ np.linalg.solve(P, error)
    return nees, loc.counters
