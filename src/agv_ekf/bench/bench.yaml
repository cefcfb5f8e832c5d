# Settings of src/agv_ekf/bench/run_bench.py (not read by ekf_node). The filter's own parameters
# come from config/ekf.yaml, the simulator's from agv_sim (its defaults), the controller's from
# agv_apf_control/config/control.yaml and the camera schedule's from agv_bt/config/bt.yaml.
robot_id: 1                   # the robot that drives its path of the scenario (paper_experiment)
sim_seed: 1                   # agv_sim hardware seed (placement error, slip, camera noise)
latency_seed: 2               # seed of the landmark delivery delays
tracking_duration_s: 60.0     # the RMSE window starts at the scenario's start_time_s and lasts this long
landmark_latency_s: [0.02, 0.10]   # each image's fixes reach the EKF this long after the image stamp (uniform)
timing_repeats: 3000          # predict / update calls timed for ekf.predict_us and ekf.update_us (median)
