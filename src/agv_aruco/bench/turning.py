"""Fix error while the platform turns: the stamped platform/joint_states against arrival stamping.

Part of agv_aruco's bench (``run_bench.py --only turning``). Each case renders one frame
(agv_sim.render) at the camera's true platform angle theta_p(t_img) while the platform turns at a
constant rate, builds the node's ``AngleHistory`` from the 50 Hz joint states the way
``ros_node.on_angle`` does under one of two timing models, takes theta_p at the image stamp like
``ros_node.process`` and runs the pipeline with it:

- ``stamped``: header.stamp = ``nh.now()`` on the Mega when the servo's status packet arrived
  (firmware). Its error against the true read time is rosserial's time sync (the device adds the
  whole request->reply delay to the host's time, so its clock runs ahead by the request's uplink:
  the 16-byte frame at the link's baud plus the host latency) plus the drift of the Mega's clock
  since the last sync (``--clock-ppm`` x the time since it, sync every 2.5 s) and millis()'s
  truncation; theta_p sigma ``timing.angle_stamp_sigma_s`` x the history's rate, as the node.
- ``arrival``: a zero stamp, stamped by the node on arrival (the fallback): the read time plus the
  66-byte JointState frame at the baud plus the host latency plus the delivery from the bridge to the
  aruco node's callback (TCPROS, and the callback waiting for the GIL while the node processes an
  image): lognormal with median 3 ms and p90 31 ms (``--delivery-ms``), the arrival delay measured in
  the simulated experiment where the angle was stamped on arrival (README "Platform motion");
  theta_p sigma = ``timing.angle_latency_s`` x the history's rate, as the node.

Both see the same samples (AX-12A positions quantised to 1024 steps over 300 deg), the same image
and only the samples that have arrived ``--image-latency-ms`` after the image stamp (the frame
reaches the node later than its stamp). The host latency (USB serial of the Mega's 16U2 and the
bridge's read; uniform in ``--host-ms``) and the clock error are assumptions, stated with the figures;
everything else is the firmware's and the node's code path. Rates: uniform in +-``--rates``
rad/s, up to the Moving Speed the firmware commands (robot.yaml servo.max_speed_rad_s 3.0).
"""
import math

import numpy as np

from agv_common.angles import angle_diff
from agv_common.transforms import relative2d

from agv_aruco.history import AngleHistory
from agv_aruco.pipeline import estimate_for

SAMPLE_PERIOD_S = 0.020                  # firmware PUBLISH_PERIOD_MS (measured in simavr: 20 ms apart)
RAW_PER_RAD = 1024.0 / math.radians(300.0)
SERVO_REPLY_S = 0.0006                   # AX-12A return delay 500 us + 8 status bytes at 1 Mbps
# rosserial frames (8 bytes framing): time request 8 B payload; JointState of one joint 'platform_joint':
# header 4 + 8 + 4 (empty frame_id), name 4 + 4 + 14, position 4 + 8, velocity 4, effort 4 = 58 B.
TIME_REQUEST_BYTES = 8 + 8
JOINT_STATE_BYTES = 8 + 16 + 4 + 4 + len("platform_joint") + 4 + 8 + 4 + 4
SYNC_PERIOD_S = 2.5                      # ros_lib: a time request every SYNC_SECONDS x 500 ms
MODELS = ("stamped", "arrival")


def frame_s(n_bytes, baud):
    return 10.0 * n_bytes / float(baud)


class LinkModel:
    """Timing of the platform's joint states: the assumptions of the module docstring."""

    def __init__(self, baud, host_ms, clock_ppm, image_latency_ms, delivery_ms=(3.0, 31.0)):
        self.baud = baud
        self.delivery_median_s = delivery_ms[0] / 1e3
        self.delivery_sigma = math.log(delivery_ms[1] / delivery_ms[0]) / 1.2816   # lognormal: p90 / median
        self.host_s = (host_ms[0] / 1e3, host_ms[1] / 1e3)
        self.clock_ppm = clock_ppm
        self.image_latency_s = image_latency_ms / 1e3

    def host(self, rng):
        return rng.uniform(*self.host_s)

    def delivery(self, rng):
        return self.delivery_median_s * math.exp(self.delivery_sigma * rng.standard_normal())

    def sync_error(self, rng):
        """Device clock minus host clock (s) for one case: the time request's uplink, then drift."""
        uplink = frame_s(TIME_REQUEST_BYTES, self.baud) + self.host(rng)
        drift = rng.choice((-1.0, 1.0)) * self.clock_ppm * 1e-6 * rng.uniform(0.0, SYNC_PERIOD_S)
        return uplink + drift

    def samples(self, rng, t_img, theta_img, rate):
        """[(read time, stamp, arrival, raw-quantised angle)] around ``t_img``, 50 Hz, random phase, of a
        platform at ``theta_img`` (rad) at ``t_img`` turning at ``rate`` (rad/s)."""
        offset = self.sync_error(rng)
        phase = rng.uniform(0.0, SAMPLE_PERIOD_S)
        out = []
        for k in range(-30, 30):
            t_read = t_img + phase + k * SAMPLE_PERIOD_S
            t_answer = t_read + SERVO_REPLY_S
            stamp = math.floor((t_answer + offset) * 1e3) / 1e3          # millis()-based nh.now()
            arrival = t_answer + frame_s(JOINT_STATE_BYTES, self.baud) + self.host(rng) + self.delivery(rng)
            raw = round((theta_img + rate * (t_read - t_img)) * RAW_PER_RAD)     # Present Position
            out.append((t_read, stamp, arrival, raw / RAW_PER_RAD))
        return out


def theta_estimate(model, samples, t_img, timing, image_latency_s):
    """(theta_p, theta_p sigma) the node takes for an image stamped ``t_img`` (ros_node.on_angle/process)."""
    history = AngleHistory(timing.angle_history_s)
    seen = [s for s in samples if s[2] <= t_img + image_latency_s]
    for _t_read, stamp, arrival, angle in sorted(seen, key=lambda s: s[2]):     # in arrival order
        history.add(stamp if model == "stamped" else arrival, angle)
    theta = history.at(t_img, timing.angle_max_gap_s)
    latency = timing.angle_time_sigma_s(unstamped=(model == "arrival"))
    return theta, history.timing_sigma(t_img, latency, timing.angle_rate_window_s, timing.angle_max_gap_s)


def turning_rate(rng, max_rate):
    return rng.choice((-1.0, 1.0)) * rng.uniform(0.5, max_rate)


def bench_turning(pipe, renderer, rng, link, timing, frames, max_rate, landmark_case, device_case, other_id):
    """Per model: landmark fix heading (deg) and position (m) errors, their 3-DOF NEES, device
    relative position errors (m), |theta_p error| of the landmark cases (deg), and fix / estimate counts."""
    res = {m: {"head": [], "pos": [], "nees": [], "dev": [], "theta_deg": [], "fixes": 0, "devices": 0}
           for m in MODELS}
    for _ in range(frames):
        lm, obs, theta_c, _dist = landmark_case(rng, pipe.landmarks.items)
        rate = turning_rate(rng, max_rate)
        t_img = 100.0 + rng.uniform(0.0, 1.0)
        samples = link.samples(rng, t_img, theta_c, rate)
        image = renderer.render_from_pose(obs, theta_c, [], rng=rng)
        for model in MODELS:
            theta, sigma = theta_estimate(model, samples, t_img, timing, link.image_latency_s)
            if theta is None:
                continue
            r = res[model]
            r["theta_deg"].append(abs(math.degrees(theta - theta_c)))
            for est in pipe.process(image, renderer.K, renderer.D, theta, None, theta_p_sigma_rad=sigma).landmarks:
                if est.landmark_id != lm.id:
                    continue
                r["fixes"] += 1
                e = np.array([est.robot_pose[0] - obs[0], est.robot_pose[1] - obs[1],
                              angle_diff(est.robot_pose[2], obs[2])])
                r["head"].append(abs(math.degrees(e[2])))
                r["pos"].append(math.hypot(e[0], e[1]))
                r["nees"].append(float(e @ np.linalg.solve(est.covariance, e)))
    for _ in range(frames):
        obs, theta_c, other, other_tp = device_case(rng)
        rate = turning_rate(rng, max_rate)
        t_img = 100.0 + rng.uniform(0.0, 1.0)
        samples = link.samples(rng, t_img, theta_c, rate)
        image = renderer.render_from_pose(obs, theta_c, [(other_id, other, other_tp)], rng=rng)
        truth = relative2d(obs, other)
        for model in MODELS:
            theta, sigma = theta_estimate(model, samples, t_img, timing, link.image_latency_s)
            if theta is None:
                continue
            est = estimate_for(pipe.process(image, renderer.K, renderer.D, theta, obs, method="paper"), other_id)
            if est is not None:
                res[model]["devices"] += 1
                res[model]["dev"].append(math.hypot(est.relative[0] - truth[0], est.relative[1] - truth[1]))
    return res


def turning_keys(out, res, chi2_3dof, median, p90):
    for model, r in res.items():
        out["vision.fix_err_turning_deg.%s.median" % model] = median(r["head"])
        out["vision.fix_err_turning_deg.%s.p90" % model] = p90(r["head"])
        out["vision.fix_pos_err_turning_m.%s.median" % model] = median(r["pos"])
        out["vision.fix_pos_err_turning_m.%s.p90" % model] = p90(r["pos"])
        out["vision.device_err_turning_m.%s.median" % model] = median(r["dev"])
        out["vision.device_err_turning_m.%s.p90" % model] = p90(r["dev"])
        out["vision.theta_p_err_turning_deg.%s.median" % model] = median(r["theta_deg"])
        out["vision.theta_p_err_turning_deg.%s.p90" % model] = p90(r["theta_deg"])
        out["vision.fix_nees_in_2sigma_turning.%s" % model] = (
            float(np.mean(np.asarray(r["nees"]) <= chi2_3dof)) if r["nees"] else float("nan"))
        out["vision.fixes_turning.%s" % model] = r["fixes"]
        out["vision.devices_turning.%s" % model] = r["devices"]
