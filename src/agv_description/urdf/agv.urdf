<?xml version="1.0"?>
<!-- One AGV with its rotating ArUco device (SPEC Secs. 1-2). Link names carry no prefix:
     robot_state_publisher's tf_prefix (robotN) makes them robotN/base_link etc.
     Every dimension here equals a key of config/robot.yaml; test/unit/test_urdf_consistency.py
     fails when they drift apart. Plain URDF: Debian has no xacro. -->
<robot name="agv">
  <material name="body_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="white"><color rgba="0.95 0.95 0.95 1"/></material>
  <material name="camera_grey"><color rgba="0.6 0.6 0.65 1"/></material>

  <!-- base_link: on the floor under the wheel axle centre, x forward (REP 103). -->
  <link name="base_link"/>

  <!-- body.radius_m = 0.20, body.height_m = 0.15 (cylinder from 0.02 m to the top) -->
  <joint name="body_joint" type="fixed">
    <parent link="base_link"/><child link="body_link"/>
    <origin xyz="0 0 0.085" rpy="0 0 0"/>
  </joint>
  <link name="body_link">
    <visual><geometry><cylinder radius="0.20" length="0.13"/></geometry><material name="body_grey"/></visual>
    <collision><geometry><cylinder radius="0.20" length="0.13"/></geometry></collision>
  </link>

  <!-- drive.wheel_radius_m = 0.035, drive.wheel_separation_m = 0.24 -->
  <joint name="left_wheel_joint" type="fixed">
    <parent link="base_link"/><child link="left_wheel_link"/>
    <origin xyz="0 0.12 0.035" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="left_wheel_link">
    <visual><geometry><cylinder radius="0.035" length="0.02"/></geometry><material name="black"/></visual>
  </link>
  <joint name="right_wheel_joint" type="fixed">
    <parent link="base_link"/><child link="right_wheel_link"/>
    <origin xyz="0 -0.12 0.035" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="right_wheel_link">
    <visual><geometry><cylinder radius="0.035" length="0.02"/></geometry><material name="black"/></visual>
  </link>

  <!-- Part 1, the hexagon, fixed to the body: device.hexagon (apothem 0.04808, centre z 0.22,
       face height 0.06). Drawn as its inscribed cylinder. device.axis_xy_m = [0, 0]. -->
  <joint name="hexagon_joint" type="fixed">
    <parent link="base_link"/><child link="hexagon_link"/>
    <origin xyz="0 0 0.22" rpy="0 0 0"/>
  </joint>
  <link name="hexagon_link">
    <visual><geometry><cylinder radius="0.04808" length="0.06"/></geometry><material name="white"/></visual>
  </link>

  <!-- The AX-12A turns platform_link about z: device.platform_z_m = 0.25,
       servo limits +-150 deg = +-2.6179938779914944 rad. -->
  <joint name="platform_joint" type="revolute">
    <parent link="base_link"/><child link="platform_link"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.2"/>
  </joint>
  <link name="platform_link"/>

  <!-- Part 3, the cube, on the platform: device.cube (apothem 0.015 -> side 0.03, centre z 0.275). -->
  <joint name="cube_joint" type="fixed">
    <parent link="platform_link"/><child link="cube_link"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="cube_link">
    <visual><geometry><box size="0.03 0.03 0.03"/></geometry><material name="white"/></visual>
  </link>

  <!-- camera.mount_xyz_m = [0.03, 0, 0.08] in platform_link; optical frame z forward, x right. -->
  <joint name="camera_joint" type="fixed">
    <parent link="platform_link"/><child link="camera_link"/>
    <origin xyz="0.03 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="camera_link">
    <visual><origin xyz="-0.0125 0 0"/><geometry><box size="0.025 0.09 0.025"/></geometry><material name="camera_grey"/></visual>
  </link>
  <joint name="camera_color_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_color_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="camera_color_optical_frame"/>
</robot>
