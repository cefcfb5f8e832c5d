# agv_sim parameters (both nodes load this file as their private parameters: ~render, ~drive, ...).
# The robot's nominal hardware (wheel radius, ticks, camera K/D/size/rate, servo range and speed) is
# robot.yaml (~robot in the robot's namespace); this file holds only what the simulator adds:
# how reality differs from the nominal numbers, noise, rates and time. Units in the key names.
render:                       # camera image synthesis (agv_sim.render)
  background_gray: 140        # wall/floor behind everything, gray level 0..255
  body_gray: 70               # robot body cylinder
  device_gray: 100            # device column, tops, spacers
  white_level: 235            # printed white (markers, faces)
  black_level: 25             # printed black
  near_plane_m: 0.05          # geometry closer to the camera is not drawn
  cull_margin_frac: 0.2       # robots/diamonds whose bounding sphere misses the image widened by this are skipped
  body_facets: 24             # polygons of the body cylinder
  texture_px_per_module: 24   # marker bitmap texels per module; a 5 cm marker is drawn minified (exact edges) from 0.37 m on
  diamond_px_per_square: 120  # diamond bitmap texels per square; a diamond is drawn minified (exact edges) from 1.24 m on
  mip_oversample: 1.0         # texels per (fine) pixel a face is drawn with; 1 = edges exact at any sub-pixel phase
  mip_level_ratio: 1.4142     # size ratio of successive levels of the texture pyramid (resampling sources)
  mip_size_step: 1.02         # drawn texture sizes are rounded to a geometric grid this far apart (cache hits)
  mip_cache_size: 8           # resampled texture sizes kept per texture (LRU)
  supersample: 2              # faces warped this many times finer, then averaged over each pixel
  supersample_budget_px: 200000   # ...while one face's fine region stays below this many px
  min_view_cos: 0.05          # faces seen more edge-on than this are culled
  distortion_tiles: 4         # with nonzero camera.distortion, each face is warped as 4 x 4 pieces
  min_texture_px: 6.0         # a marker bitmap smaller than this on screen (no decodable 7x7 grid) is drawn as its mean gray
  noise_std_gray: 2.5         # Gaussian sensor noise, gray levels
  blur_sigma_px: 0.0          # optical blur (Gaussian sigma), px; 0 = off
  brightness_gain_range: [0.92, 1.08]     # per-frame random gain
  brightness_offset_range: [-8.0, 8.0]    # per-frame random offset, gray levels
  noise_bank_margin_px: 64    # the precomputed noise image is this much larger than a frame
drive:                        # base, low-level wheel controller, ground contact (agv_sim.drive)
  physics_rate_hz: 200.0      # fixed integration step (>= 100 Hz)
  lag_time_constant_s: 0.08   # first-order lag of each wheel speed loop
  max_wheel_accel_m_s2: 0.8   # wheel acceleration limit
  cmd_timeout_s: 0.5          # no cmd_vel for this long -> wheels commanded to 0 (firmware watchdog)
  wheel_radius_error: [0.004, -0.003]   # true/nominal radius - 1, [left, right]
  wheel_separation_error: 0.01          # true/nominal separation - 1
  slip_mean: 0.005            # mean fraction of wheel travel lost to slip
  slip_std: 0.01              # std of the slip fraction (Ornstein-Uhlenbeck process)
  slip_correlation_s: 0.5     # correlation time of the slip
servo:                        # AX-12A beyond robot.yaml's servo section (agv_sim.servo)
  feedback_noise_steps: 0     # +- raw steps of random feedback jitter
hardware:                     # the per-robot hardware node
  ticks_rate_hz: 50.0         # wheel_ticks
  angle_rate_hz: 50.0         # platform/joint_states (servo: model)
  state_rate_hz: 100.0        # wall-clock mode: integration/state rate (sim time: every /clock tick)
  placement_std_xy_m: 0.03    # true start = scenario initial_pose + N(0, std): the scenario pose is not ground truth
  placement_std_theta_rad: 0.03
  seed: 1                     # robot N's random streams are seeded with seed * 1000 + N
  others_max_extrapolation_s: 0.5   # other robots are extrapolated from their last state at most this long
  servo: model                # model | external (a real firmware / simavr HIL publishes platform/joint_states)
  image_encoding: mono8       # mono8 | bgr8
  cmd_reject_factor: 10.0     # cmd_vel with |v| or |omega| beyond 10x what the wheels reach (0.4 m/s -> 4 m/s, 33 rad/s) is
                              # malformed: rejected and counted like NaN (the previous command holds); below, it is clamped
                              # to robot.yaml's drive max_v_m_s and max_omega_rad_s (counted as cmd_vel/clamped)
  cmd_sources: [control]      # the only publishers (caller ids) whose cmd_vel is obeyed; relative names are in the
                              # robot's namespace (/robotN/control); [] = any publisher (a test driving the simulator)
  override_hold_s: 0.5        # s: a command on cmd_vel_override (the operator's mux input) has priority this long
  opencv_threads: 1           # cv2.setNumThreads of the hardware node (rendering); 1: one thread per robot's node, no
                              # pool threads spin-waiting on oversubscribed cores; 0: OpenCV's default (one per core)
world:                        # the world node
  real_time_factor: 1.0       # simulated s per wall s (sim time); <= 0 = as fast as possible
  clock_step_s: 0.01          # one /clock lock-step (100 Hz; physics substeps at drive.physics_rate_hz); every sim-time
                              # node receives each /clock (~0.19 ms CPU each). 0.02 (50 Hz, the wheel_ticks rate, at most
                              # 1 / hardware.ticks_rate_hz) halves that and the world node's cost (docs/BENCHMARKS.md
                              # "system"); not the default until the short_experiment passes with it on the current code
  vrpn_rate_hz: 50.0          # /vrpn_client_node/robotN/pose (at most 1 / clock_step_s; the lab's OptiTrack: 100 Hz)
  world_state_rate_hz: 25.0   # /sim/world_state (others' states for rendering; sent at once when a contact pushes)
  step_timeout_s: 2.0         # wall s without a robot's state before it is marked absent (not waited for)
  startup_timeout_s: 60.0     # wall s to wait for all robots before the clock starts anyway
  resend_period_s: 0.2        # while waiting, the current /clock is republished this often
  contact_margin_m: 0.0       # bodies closer than r_a + r_b + margin (or a wall + r) are in contact
  contact_release_m: 0.01     # a contact ends once the gap exceeds margin + this
  robots: []                  # robot ids to simulate and wait for; empty = every robot of /scenario
