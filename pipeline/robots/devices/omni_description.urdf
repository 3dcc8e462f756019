<?xml version="1.0" encoding="utf-8"?>
<!--
  The kinematic part of the Phantom Omni / Geomagic Touch URDF of the ROS drivers:
  fsuarez6/phantom_omni omni_description/urdf/omni.urdf at commit 0c8961d
  (licence: BSD, per omni_description/package.xml;
  author Francisco Suarez-Ruiz), identical joints in WPI-AIM/ros_geomagic
  geomagic_description/urdf/geomagic.urdf and bharatm11/Geomagic_Touch_ROS_Drivers.
  Changes: the <visual> elements (meshes, materials) and a comment are removed; the joints are verbatim.
  Used by tests/test_kinematics.py to check pipeline.logs.kinematics against pybullet.
-->
<robot name="phantom_omni">
  <link name="base" />
  <link name="torso" />
  <link name="upper_arm" />
  <link name="lower_arm" />
  <link name="wrist" />
  <link name="tip" />
  <link name="stylus" />
  <joint name="waist" type="revolute" >
    <parent link="base" />
    <child link="torso" />
    <origin xyz="0 0 0.09" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.98" upper="0.98" velocity="100" effort="5" />
  </joint>
  <joint name="shoulder" type="revolute" >
    <parent link="torso" />
    <child link="upper_arm" />
    <origin xyz="-0.0075 0 0.035" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="0" upper="1.75" velocity="100" effort="5" />
  </joint>
  <joint name="elbow" type="revolute" >
    <parent link="upper_arm" />
    <child link="lower_arm" />
    <origin xyz="0.0075 .134 0" rpy="-1.5 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.81" upper="1.25" velocity="100" effort="5" />
  </joint>
  <joint name="yaw" type="revolute" >
    <parent link="lower_arm" />
    <child link="wrist" />
    <origin xyz="0 0.08 0" />
    <axis xyz="0 1 0" />
    <limit lower="3.92" upper="8.83" velocity="100" effort="5" />
  </joint>
  <joint name="pitch" type="revolute" >
    <parent link="wrist" />
    <child link="tip" />
    <origin xyz="0 0.0525 0" rpy="0.5 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.5" upper="1.75" velocity="100" effort="5" />
  </joint>
  <joint name="roll" type="revolute" >
    <parent link="tip" />
    <child link="stylus" />
    <origin xyz="0 -0.023 0" rpy="3.14159 3.14159 0" />
    <axis xyz="0 1 0" />
    <limit lower="-2.58" upper="2.58" velocity="100" effort="5" />
  </joint>
</robot>
