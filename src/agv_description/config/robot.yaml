# Hardware of one AGV with its rotating ArUco device (SPEC Secs. 1-2). Load into the robot's
# namespace as ~robot (rosparam load ... robot). Override per robot only what differs.
# Every length in m, angle in rad unless the key says deg. The URDF (urdf/agv.urdf) is checked
# against these numbers by test/unit/test_urdf_consistency.py.
body:
  radius_m: 0.20            # footprint radius; contacts and the APF use it
  height_m: 0.15            # top of the body cylinder above the floor
drive:
  wheel_radius_m: 0.035     # r_w of Eqs. 37-42
  wheel_separation_m: 0.24  # L of Eq. 42
  ticks_per_revolution: 4096  # N_ticks of Eq. 37 (quadrature counts per wheel turn)
  max_wheel_speed_m_s: 0.40 # the motor driver's limit
  max_v_m_s: 0.25           # linear speed limit used by the controller's scaling (Sec. 10)
  max_omega_rad_s: 1.5      # angular speed limit used by the controller's scaling
  max_wheel_accel_m_s2: 0.8 # the motors' rim acceleration limit: cmd_vel is ramped to it, ticks implying more are refused
device:
  # The rotation axis of the platform stands at this point of base_link.
  axis_xy_m: [0.0, 0.0]
  hexagon:                  # part 1, fixed to the body; six 5 cm markers (paper)
    apothem_m: 0.04808      # face centre to axis (paper); side 5.552 cm
    marker_size_m: 0.05
    face_height_m: 0.06
    center_z_m: 0.22        # height of the face centres above the floor
  cube:                     # part 3, turns with the platform; four 2.5 cm markers (paper)
    apothem_m: 0.015        # face centre to axis (paper)
    marker_size_m: 0.025
    face_height_m: 0.03
    center_z_m: 0.275
  platform_z_m: 0.25        # origin of platform_link above the floor (top of the hexagon part)
  ids_per_robot: 10         # robot k owns 10(k-1)+1 .. 10(k-1)+10 (SPEC Sec. 2)
  # Measured placement of printed markers on their faces (device calibration, docs/CALIBRATION.md):
  # marker_id: [dx, dy, dz (m), roll, pitch, yaw (rad)] of the marker in its nominal face frame
  # (x right, y up, z out of the face); markers not listed sit as designed. Empty = as designed.
  marker_offsets: {}
camera:                     # RealSense-like colour stream
  mount_xyz_m: [0.03, 0.0, 0.08]   # optical centre in platform_link
  mount_rpy_rad: [0.0, 0.0, 0.0]   # measured camera rotation about platform_link x, y, z (mount calibration)
  width_px: 640
  height_px: 480
  fx_px: 615.0
  fy_px: 615.0
  cx_px: 320.0
  cy_px: 240.0
  distortion: [0.0, 0.0, 0.0, 0.0, 0.0]   # plumb_bob k1 k2 p1 p2 k3 (the D435 colour stream reports zeros)
  rate_hz: 15.0
servo:                      # Dynamixel AX-12A (SPEC Sec. 2)
  steps: 1024               # raw positions over the range
  range_deg: 300.0
  center_raw: 512           # raw value of theta_p = 0 (looking forward)
  zero_offset_rad: 0.0      # measured zero error (calibrate_device): platform angle = reported angle + this
  min_angle_deg: -150.0
  max_angle_deg: 150.0
  max_speed_rad_s: 3.0      # speed the firmware commands (Moving Speed); no-load max is 6.2
