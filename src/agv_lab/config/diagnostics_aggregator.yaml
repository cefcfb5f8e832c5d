# diagnostic_aggregator analyzers for the lab PC (roslaunch agv_lab master.launch diagnostics:=true).
# Every node of a robot publishes one status '<robotN>/<node>: <task>' (docs/DEVELOPING.md, "Log levels
# and diagnostics"); the groups below sort them by role for any number of robots, so rqt_robot_monitor
# shows e.g. "AGV/Estimation/robot1/ekf: estimate". timeout (s): a status not refreshed for that long
# turns STALE (its node died, or its host lost the network: WiFi); every node refreshes at 1 Hz.
analyzers:
  agv:
    type: diagnostic_aggregator/AnalyzerGroup
    path: AGV
    analyzers:
      drive:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Drive             # agv_sim hardware (simulated drive, servo, camera)
        contains: [': drive']
        timeout: 5.0
      bridge:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Platform bridge   # rotating_platform_arduino serial_node: sync with the firmware
        contains: [': rosserial link']
        timeout: 5.0
      vision:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Vision            # agv_aruco
        contains: [': vision']
        timeout: 5.0
      estimation:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Estimation        # agv_ekf: covariance, lock-out state
        contains: [': estimate']
        timeout: 5.0
      tree:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Behaviour tree    # agv_bt: the active branch
        contains: [': tree']
        timeout: 5.0
      control:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Control           # agv_apf_control
        contains: [': tracking']
        timeout: 5.0
      drivers:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Drivers           # agv_bringup driver_watchdog (real robot's driver topics), base_adapter
        contains: [': watchdog', ': base']
        timeout: 5.0
      start:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Start             # agv_bringup start tool on the lab PC: who is not ready yet
        contains: [': readiness']
        timeout: 5.0
      lab:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Lab               # agv_lab on the lab PC: the experiment node's run, the rviz markers
        contains: [': run', ': markers']
        timeout: 5.0
      simulator:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Simulator         # agv_sim world node (simulation only)
        startswith: ['sim_world']
        timeout: 5.0
