"""agv_common.diagnostics: rates, stale inputs and rejections of one node's /diagnostics status."""
from agv_common import diagnostics


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def values(report):
    return dict(report.values)


def test_rates_in_and_out_over_the_window():
    clock = Clock()
    h = diagnostics.NodeHealth(clock, {"wheel_ticks": 0.5}, window_s=2.0)
    for _ in range(100):          # 50 Hz for 2 s in, 10 Hz out
        clock.t += 0.02
        h.received("wheel_ticks")
        if round(clock.t * 50) % 5 == 0:
            h.sent("ekf/odom")
    r = h.report({})
    assert float(values(r)["in/wheel_ticks/rate_hz"]) == 50.0
    assert abs(float(values(r)["out/ekf/odom/rate_hz"]) - 10.0) <= 0.5
    assert r.level == diagnostics.OK and r.message == "ok"


def test_a_silent_watched_input_is_stale_after_its_limit():
    clock = Clock()
    h = diagnostics.NodeHealth(clock, {"wheel_ticks": 0.5})
    clock.t += 0.4
    assert h.report({}).level == diagnostics.OK          # not yet: within the limit after the start
    clock.t += 0.2
    r = h.report({})
    assert r.level == diagnostics.WARN and "stale input: wheel_ticks (never)" in r.message
    assert values(r)["in/wheel_ticks/age_s"] == "never"
    h.received("wheel_ticks")
    assert h.report({}).level == diagnostics.OK
    clock.t += 0.7
    r = h.report({})
    assert r.level == diagnostics.WARN and "wheel_ticks (0.7 s)" in r.message


def test_new_rejections_warn_once_per_period_and_are_listed_by_reason():
    clock = Clock()
    h = diagnostics.NodeHealth(clock)
    counters = diagnostics.rejection_counters({"ticks_accepted": 10, "ticks_rejected_stamp_future": 3,
                                               "cmd_vel/wrong_source": 2})
    r = h.report(counters)
    assert r.level == diagnostics.WARN and "5 inputs rejected" in r.message
    assert "ticks_rejected_stamp_future" in r.message          # the largest reason is named
    v = values(r)
    assert v["rejected/ticks_rejected_stamp_future"] == "3" and v["rejected/cmd_vel/wrong_source"] == "2"
    assert "rejected/ticks_accepted" not in v
    assert h.report(counters).level == diagnostics.OK         # nothing new since
    assert values(h.report(counters))["rejected_in_period"] == "0"
    counters["cmd_vel/wrong_source"] += 1                       # the one that grew is named, not the largest
    r = h.report(counters)
    assert "1 inputs rejected" in r.message and "cmd_vel/wrong_source" in r.message


def test_worse_only_raises_the_level():
    r = diagnostics.Report(diagnostics.WARN, "stale input: x")
    r.worse(diagnostics.OK, "fine")
    assert r.level == diagnostics.WARN and r.message == "stale input: x"
    r.worse(diagnostics.ERROR, "no sync")
    assert r.level == diagnostics.ERROR and r.message == "no sync; stale input: x"
