<launch>
  <!-- camera:=usb_cam: a UVC webcam through usb_cam's usb_cam_node, included inside /robotN by robot.launch;
       its ~image_raw and ~camera_info are remapped to camera/color/image_raw and camera/color/camera_info
       (INTERFACES.md), frame robotN/camera_color_optical_frame (the URDF's). The intrinsics come from the
       calibration file camera_info_url (docs/DEPLOYMENT.md): without one, camera_info is uncalibrated and
       agv_aruco rejects the images. Resolution and rate must be robot.yaml's camera width_px, height_px, rate_hz
       (checked by test/unit/test_launch_files.py). -->
  <arg name="robot_id" doc="robot number N"/>
  <arg name="driver_package" default="$(find usb_cam)"
       doc="camera:=usb_cam needs the usb_cam package: sudo apt install ros-noetic-usb-cam (or camera:=realsense|none)"/>
  <arg name="video_device" default="/dev/video0" doc="V4L2 device of the camera"/>
  <arg name="camera_info_url" default="" doc="file:///... calibration YAML of this camera (camera_calibration's output)"/>
  <arg name="color_width" default="640" doc="px, = robot.yaml camera.width_px"/>
  <arg name="color_height" default="480" doc="px, = robot.yaml camera.height_px"/>
  <arg name="color_fps" default="15" doc="Hz, = robot.yaml camera.rate_hz"/>
  <node pkg="usb_cam" type="usb_cam_node" name="usb_cam" respawn="true" respawn_delay="2">
    <param name="video_device" value="$(arg video_device)"/>
    <param name="image_width" value="$(arg color_width)"/>
    <param name="image_height" value="$(arg color_height)"/>
    <param name="framerate" value="$(arg color_fps)"/>
    <param name="pixel_format" value="yuyv"/>
    <param name="io_method" value="mmap"/>
    <param name="camera_frame_id" value="robot$(arg robot_id)/camera_color_optical_frame"/>
    <param name="camera_name" value="robot$(arg robot_id)_camera"/>
    <param name="camera_info_url" value="$(arg camera_info_url)"/>
    <remap from="usb_cam/image_raw" to="camera/color/image_raw"/>
    <remap from="usb_cam/camera_info" to="camera/color/camera_info"/>
  </node>
</launch>
