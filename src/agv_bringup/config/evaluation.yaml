# Evaluation of a recorded run (scripts/evaluate, scripts/run_experiment; agv_bringup.report).
# Robot size comes from robot.yaml (body.radius_m: contact = centre distance < 2 radii), the APF
# radii r, R drawn in the figures from the controller's own parameter file (one value, one place).
sample_dt_s: 0.05          # grid step of the pairwise robot distances, s (truth is 100 Hz; 20 Hz suffices)
figure_dpi: 110            # resolution of the Figure 8 PNGs, dots per inch
apf_params_file: ../../agv_apf_control/config/control.yaml   # relative to this file
apf_r_key: r_m             # key of r (Eq. 50) in that file, m
apf_R_key: R_m             # key of R (Eq. 50) in that file, m
done_criteria:             # issue 8 "Done when", checked for every moving robot and printed in report.md
  ekf_rmse_xy_m: 0.03      # EKF position RMSE against ground truth at most this, m
  track_final_m: 0.05      # final distance to the virtual robot at most this, m
  min_distance_m: 0.45     # minimum centre distance to any other robot at least this (= APF r), m
