# agv_aruco / aruco_node private parameters (SPEC Secs. 3-6). Loaded inside the <node> tag, so
# every top-level key is ~key. Lengths m, angles rad, image quantities px, times s.
# The geometry (marker sizes, apothems, camera mount, landmark map) is NOT here: it comes from
# /scenario and robot (agv_common.config), so the simulator and the detector share it.

dictionary: DICT_5X5_1000     # OpenCV ArUco dictionary of every marker (SPEC Sec. 2)
opencv_threads: 1             # cv2.setNumThreads of aruco_node; 1: detection in the node's own thread (on a shared
                              # or oversubscribed CPU OpenCV's pool threads spin-wait: 20 ms CPU per frame vs 14);
                              # 0: OpenCV's default (one thread per core)
joint_states_publishers: []   # caller ids (node names; relative: in the robot's namespace) whose platform/joint_states
                              # are used, [] = any; others are refused and counted (platform_angle_wrong_source):
                              # fixes made with a forged angle would agree on a wrong heading. robot.launch sets
                              # [hardware] (simulator) or [serial_node] (platform bridge)
method: paper                 # paper: per-marker centres averaged by area (Eqs. 8-18, the default)
                              # rigid: one solvePnP over all corners of a device's faces (beyond the paper)

detector:
  corner_refine_win_size_px: 5      # half window of the sub-pixel corner refinement (CORNER_REFINE_SUBPIX)
  corner_refine_max_iterations: 30  # iterations of the sub-pixel refinement
  corner_refine_min_accuracy_px: 0.01  # stop the refinement when a corner moves less than this
  min_marker_perimeter_rate: 0.02   # smallest marker perimeter as a fraction of the image's larger side
                                    # (OpenCV's minMarkerPerimeterRate; 0.02 x 640 = 12.8 px)
  bit_margin_per_cell: 0.25         # part of each bit cell left out at each side when OpenCV reads a candidate's bits
                                    # (perspectiveRemoveIgnoredMarginPerCell; it keeps int(this x bit_pixels_per_cell)
                                    # px, so 0.25-0.49 all leave 1 of 4 px). OpenCV's 0.13 keeps 0 px: on 10-12 px
                                    # markers (2.5-3 m, 1.5-1.7 px per module) each bit then averages in its
                                    # neighbours and the device is missed (README "At range"); default 0.13
  bit_pixels_per_cell: 4            # px per bit cell of the warped candidate (perspectiveRemovePixelPerCell); default 4
  error_correction_rate: 0.6        # bits corrected / the dictionary's capacity (DICT_5X5_1000: 2; OpenCV's
                                    # errorCorrectionRate; 0.6 -> 1 bit). 1.0 (2 bits) finds 95 % instead of 89 % of
                                    # the devices at 2.5-3 m but read 7 markers with a wrong id in 300 frames; default 0.6
  edge_refine_passes: 2             # passes of agv_aruco.refine (border edge lines) on every kept marker;
                                    # 0 = OpenCV's corners only (biased ~5 % small on 12 px markers)
  edge_refine_profile_modules: [-0.5, 0.5]  # each intensity profile across a side runs from 0.5 module inside
                                    # (black border) to 0.5 module outside (quiet zone) of the current side line.
                                    # 1 pass of [-0.5, 1.0] (13 samples) is faster and more accurate (BENCHMARKS "vision")
                                    # but leaves the paper heading's covariance over-confident: not the default
  edge_refine_profile_samples: 9    # samples per profile (1/8 module apart)
  edge_refine_side_fraction: [0.2, 0.8]   # part of each side (from corner i to i+1) sampled for its edge line
  edge_refine_points_per_side: 8    # intensity profiles across each side per pass
  edge_refine_min_contrast_gray: 20.0     # a profile whose max - min is below this (gray levels) is not used
  pattern_refine_max_side_px: 24.0  # device markers whose side sqrt(area) is at most this (px) are then refined on
                                    # their known bit pattern (agv_aruco.pattern: every module edge, one homography;
                                    # the edge lines leave 12-20 px markers ~0.4 px small); 0 = off
  pattern_refine_passes: 2          # linear updates of each marker's homography on its module edges; default 2
  pattern_refine_profile_samples: 9 # samples across each module edge per profile; default 9
  pattern_refine_profile_span_modules: 0.5   # each profile runs this far either side of the edge, modules; default 0.5
  pattern_refine_max_move_modules: 1.0       # a fit ending farther than this from its coarse outline has not
                                             # converged: the marker keeps its edge-line corners, modules; default 1

roi:                          # region-of-interest detection (agv_aruco.roi, README "Region of interest"): the markers
                              # are searched in crops around where the previous frame had them; corners identical to
                              # a full-frame scan's (refined on the full image)
  enabled: true               # false: every frame is scanned whole
  full_scan_every: 5          # a full-frame scan at least every this many frames (new markers are found there;
                              # frames); also with no prior, after a lost expected marker (lost_scan_same_frame) and
                              # after max_gap_s
  margin_px: 16.0             # each crop reaches this far beyond its marker's box, each side (px; >= 12: the
                              # adaptive threshold's 23 px window must see the same pixels as in the full frame)
  margin_side_fraction: 0.5   # plus this x the marker's side (px/px): robots moving relative to each other move near
                              # markers more pixels (0.3 m/s over a 15 Hz frame at 0.5 m: ~0.4 side)
  margin_motion_fraction: 0.5 # plus this x |predicted shift| of the camera's yaw change since the last frame
                              # (platform angle + EKF heading; the crop is moved by the shift itself) (px/px)
  entry_strip_px: 64.0        # while the camera yaws (>= 1 px shift at the image edge): a strip this wide plus 1.5 x
                              # the shift along the side it turns away from is searched too: markers entering the
                              # view (a 64 px strip holds a 45 px marker and the margin) (px); 0 = off
  max_gap_s: 0.5              # both frames stamped and further apart than this: full-frame scan (s)
  memory_frames: 2            # a marker lost at most this many frames ago keeps its crop (moved with the camera's yaw),
                              # not expected in it: far markers at the detection limit come and go (frames); 0 = off
  lost_scan_same_frame: false # a crop lost a marker it was expected to hold (predicted inside the image): true = the
                              # same frame is scanned whole at once (the fallback), false = the next frame is. false:
                              # on the bench's sequences none of those same-frame scans found the marker again (it had
                              # left the view or fallen below detection) and they made ROI dearer than full frames
  crops: separate             # separate: one crop per marker, overlapping crops merged; union: one box around all

min_marker_area_px: 40.0      # Shoelace area (Eq. 13) below which a marker is ignored and counted
max_reprojection_error_px: 2.0   # a marker or diamond pose whose RMS reprojection error exceeds this is rejected
ambiguity_ratio: 0.6          # IPPE: flag ambiguous when best_error / second_error > this (0..1; 1 = never)
ambiguous_below_px: 0.1       # method paper: the heading face's other IPPE branch fitting within this RMS (px) also
                              # widens the heading variance to the branches' gap (both explain the corners to within
                              # their noise, the ratio above compares noise); 0 = the ratio only. 0.1: far paper
                              # headings calibrated (README "Ambiguity") without widening those at 1-1.5 m
sqpnp_above_rms_px: 0.3       # per marker, SQPnP's global optimum backs up IPPE_SQUARE (OpenCV 4.10's is inexact on
                              # oblique views) only when IPPE's best RMS reprojection error exceeds this; 0 = always
rigid_planar_fit: true        # method rigid: after the 6-DOF solvePnP, fit only (x, y, theta) of the observed
                              # robot (it stands on the floor; tried from both IPPE branches of its largest face)
rigid_yaw_seeds: 12           # method rigid: the planar fit is also started from this many headings spread over the
                              # circle (a far one-face view has a mirrored minimum the other starts can miss); of
                              # the fits showing every face from the front the lowest RMS over all corners wins; 0 = none
planar_fit_iterations: 5      # Gauss-Newton steps of the planar fits (rigid devices, landmark refinement)
planar_fit_tolerance: 1.0e-3  # stop when a step changes x, y (m) and theta (rad) by less than this (Gauss-Newton
                              # converges quadratically here: a 0.45 mm step is followed by a 0.14 um one, so the
                              # pose after a step below 1 mm is within ~1 um; 1e-6 cost one more Jacobian per fit)
ambiguous_heading: false      # false: an ambiguous hexagon marker never sets the heading when another face does

landmark:
  use_marker_corners: true    # solvePnP on the 4 inner corners plus the 16 corners of the diamond's markers
                              # (false: the 4 inner corners only, IPPE_SQUARE)
  inner_corner_win_px: 5      # half window of cv2.cornerSubPix re-run on the diamond's inner corners
                              # (predicted by the homography of the 16 marker corners); 0 = keep the prediction
  inner_corner_iterations: 30 # cornerSubPix iterations
  inner_corner_eps_px: 0.001  # cornerSubPix stops when a corner moves less than this
  duplicate_solution_rad: 0.02  # pose candidates whose rotations differ less than this are one candidate
  planar_refine: true         # refine (x, y, theta) of base_link with the camera's known height/tilt
                              # (beyond the paper; false = the exact 6-DOF chain of Eqs. 19-23 only)
  max_ambiguous_heading_gap_rad: 0.05   # two pose branches fit about equally well (RMS ratio > ambiguity_ratio)
                              # and their headings differ by more than this: the diamond is dropped and counted
                              # (ambiguous_diamond); below it the heading sigma is widened to the gap

covariance:
  # Per-output standard deviations grow with distance and shrink with pixel area (SPEC Sec. 4/6):
  #   sigma_px   = max(reprojection_error_px, pixel_noise_floor_px)
  #   s          = sigma_px / sqrt(area_px)            (relative size of the corner noise)
  #   sigma_depth   = depth_gain   * distance_m * s + position_floor_m     (along the camera ray)
  #   sigma_lateral = lateral_gain * distance_m * s + position_floor_m     (across it)
  #   sigma_heading = heading_gain * s + heading_floor_rad
  # The gains were fitted on agv_sim.render frames (default noise) so that the squared normalized
  # errors have their chi-square 90 % quantile: 90 % of the position errors fall inside the 90 %
  # ellipse and 90 % of the heading errors inside 1.645 sigma. The errors are heavier-tailed than
  # Gaussian, so the core is conservative (median NEES ~0.2) and the rare big errors are left to the
  # EKF's Mahalanobis gate. See README "Covariance check". Sigmas are capped at max_sigma_*.
  # Every sigma of a model is then multiplied by its `inflation`, measured on rendering conditions the gains
  # were not fitted on (README "Inflation").
  pixel_noise_floor_px: 0.3
  device_paper:               # method paper (per-marker IPPE; heavy-tailed heading errors far away)
    depth_gain: 1.38
    lateral_gain: 0.345
    heading_gain: 5.4
    position_floor_m: 0.0023
    heading_floor_rad: 0.04
    inflation: 1.6            # every sigma above x this (1 = as fitted on agv_sim's default frames). 1.6: the
                              # largest factor two bench runs needed (1.39, 1.55: blur 0.8 px at 1-1.5 m) for 90 %
                              # of the errors to lie in the 2-sigma region in every range bin under every
                              # unseen rendering condition (README "Covariance check")
  device_rigid:               # method rigid (planar fit over all hexagon corners)
    depth_gain: 0.174         # depth/lateral/heading gains: only without the planar fit (cube faces alone, or
    lateral_gain: 0.058       # rigid_planar_fit false, or information_gain 0)
    heading_gain: 3.08
    position_floor_m: 0.0001  # added to every position sigma (0.00058 when the gains above were the model)
    heading_floor_rad: 0.003  # added to the heading sigma (0.0308 when the gains above were the model)
    inflation: 1.45           # as device_paper.inflation: the bench (seed 1, BENCHMARKS "vision") measured 1.43 (noise 7 grey at
                              # 2.5-3 m) for the information model; 2.1 with the gains and the edge-line corners
    information_gain: 1.0     # > 0: with the planar fit, cov = (inflation gain sigma_px)^2 inv(J'J) + floors^2 (J: the
                              # fit's Jacobian at its solution, px per m, m, rad) + g g' towards an equally good other
                              # minimum (g = its pose - ours; README "Covariance"); 0 = the gains above
    information_floor_px: 0.1 # sigma_px = max(RMS of the planar fit, this) in the information model (px)
  landmark:                   # landmark fixes (covariance.landmark_covariance): the diamond's rotation phi moves
                              # the robot on a circle around it, so heading and lateral position are correlated
                              # (cov += sigma_phi^2 g g', g = [-ly, lx, 1], l = base - landmark), and
                              # sigma_phi = heading_gain * s / (|sin(view angle)| + half side / distance) + floor:
                              # a diamond seen head-on gives a wider heading sigma than an oblique one.
                              # depth/lateral gains: the position error left after that rotation part.
                              # Fitted on 600 rendered fixes 0.8-3 m, 0-50 deg off the normal (+10 % margin; heading gain
                              # and floor jointly, head-on and oblique views each at the chi-square 90 % point).
    depth_gain: 0.08
    lateral_gain: 0.03
    heading_gain: 0.7
    position_floor_m: 0.0012
    heading_floor_rad: 0.0006
    inflation: 1.7            # as device_paper.inflation (also scales the rotation term sigma_phi). 1.6 was measured
                              # first (1.56, 1.61: gamma 1.6 / contrast 0.75 at 2.5-3 m); with detector.bit_margin_per_cell
                              # (more far fixes) the bench's gamma bin at 2.5-3 m needed 1.00, 1.05, 0.99 x that
                              # (seeds 1, 1234, 99; 78-324 fixes): 1.6 x 1.05 rounded up. Every other condition's bins
                              # need <= 0.87 x 1.6 (README "Inflation")
  max_sigma_m: 5.0
  max_sigma_rad: 3.14

timing:
  angle_history_s: 2.0        # how much platform/joint_states history is kept to interpolate to the image stamp
  angle_max_gap_s: 0.25       # an image further than this from any platform/joint_states sample: frame skipped, counted
  odom_max_age_s: 0.5         # ekf/odom older than this (vs. the image stamp): the `global` fields are not filled
  log_throttle_s: 5.0         # minimum time between two log lines of one kind
  stats_period_s: 30.0        # period of the info line with the frame and rejection counters
  angle_latency_s: 0.03       # FALLBACK only, for a platform/joint_states without stamp (zero header.stamp; the
                              # firmware and the simulator stamp theta_p when the servo is read, and then it is 0):
                              # such samples are stamped on arrival, so the angle taken for an image may be off in
                              # time by this much (s; transport, 20 ms sample period). A landmark fix's theta_p
                              # sigma is then |platform rate| x this (README "Platform motion"); 0 = off
  angle_stamp_sigma_s: 0.01   # time std of a STAMPED platform/joint_states sample (s): rosserial's time sync puts the
                              # Mega's clock ahead by the time request's uplink and lets it drift between syncs; a
                              # landmark fix's theta_p sigma is then |platform rate| x this. 0.01 s: fixes taken while
                              # turning inside their 2-sigma region (bench `turning`, BENCHMARKS "Platform turning")
  angle_rate_window_s: 0.1    # the platform rate is the larger |mean rate| over this window before and after the stamp
