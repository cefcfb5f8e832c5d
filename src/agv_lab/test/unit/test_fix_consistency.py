"""fix_consistency: a consistent covariance gives 95.4 % within 2 sigma; a too tight one much less."""
import numpy as np
import pytest

from agv_lab.calibration import consistency


def _fixes(cov_scale, n=4000, seed=0):
    rng = np.random.default_rng(seed)
    cov = np.diag([0.004 ** 2, 0.006 ** 2, 0.01 ** 2])
    truth = np.column_stack([np.linspace(0, 100, 1001), np.linspace(0, 2, 1001), np.ones(1001), np.zeros(1001)])
    t = rng.uniform(0, 100, n)
    err = rng.multivariate_normal(np.zeros(3), cov, n)
    fixes = [(ti, ti / 50.0 + e[0], 1.0 + e[1], e[2], tuple((cov * cov_scale).ravel())) for ti, e in zip(t, err)]
    return consistency.fix_errors(fixes + [(200.0, 0, 0, 0, tuple(np.eye(3).ravel()))], truth)


def test_consistent_covariances_hold_95_percent():
    errors, covs = _fixes(1.0)
    assert len(errors) == 4000                              # the fix outside the reference is left out
    c = consistency.consistency(errors, covs)
    for value in (c.within_2sigma_x, c.within_2sigma_y, c.within_2sigma_theta, c.within_2sigma_mahalanobis):
        assert value == pytest.approx(0.954, abs=0.015)


def test_too_tight_covariances_are_seen():
    c = consistency.consistency(*_fixes(0.25))              # sigma half the real spread
    assert c.within_2sigma_x == pytest.approx(0.683, abs=0.03) and c.within_2sigma_mahalanobis < 0.6
