<launch>
  <!-- camera:=realsense: an Intel RealSense (D435) colour stream through realsense2_camera's rs_camera.launch,
       included inside /robotN by robot.launch, so it publishes camera/color/image_raw and camera/color/camera_info
       there (INTERFACES.md). Frames: tf_prefix robotN/camera gives robotN/camera_color_optical_frame, the URDF's
       frame; publish_tf false, since robot_state_publisher already places the camera links from the URDF.
       Only the colour stream: depth, infrared and the point cloud are off (nothing here uses them).
       The resolution and rate must be robot.yaml's camera width_px, height_px, rate_hz
       (test/unit/test_launch_files.py checks these defaults against it). -->
  <arg name="robot_id" doc="robot number N"/>
  <arg name="driver_package" default="$(find realsense2_camera)"
       doc="camera:=realsense needs the realsense2_camera package: sudo apt install ros-noetic-realsense2-camera (or camera:=usb_cam|none)"/>
  <arg name="serial_no" default="" doc="the camera's serial number (empty: the only one connected)"/>
  <arg name="color_width" default="640" doc="px, = robot.yaml camera.width_px"/>
  <arg name="color_height" default="480" doc="px, = robot.yaml camera.height_px"/>
  <arg name="color_fps" default="15" doc="Hz, = robot.yaml camera.rate_hz"/>
  <include file="$(arg driver_package)/launch/rs_camera.launch">
    <arg name="camera" value="camera"/>
    <arg name="tf_prefix" value="robot$(arg robot_id)/camera"/>
    <arg name="publish_tf" value="false"/>
    <arg name="serial_no" value="$(arg serial_no)"/>
    <arg name="enable_color" value="true"/>
    <arg name="color_width" value="$(arg color_width)"/>
    <arg name="color_height" value="$(arg color_height)"/>
    <arg name="color_fps" value="$(arg color_fps)"/>
    <arg name="enable_depth" value="false"/>
    <arg name="enable_infra1" value="false"/>
    <arg name="enable_infra2" value="false"/>
    <arg name="enable_pointcloud" value="false"/>
  </include>
</launch>
