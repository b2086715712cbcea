<?xml version="1.0"?>
<!-- The two-link planar arm of Sciavicco & Siciliano with the paper's Table I
     (docs/dynamics.md, docs/paper.md §7). The arm turns about z; load it with gravity (0, -9.81, 0).
     Motor 2 (m_m2 = 5 kg at the elbow, rotor inertia I_m2 = 0.01 kg m² about z) is a link
     welded to link 1. Rotor inertias reflected through the gears (k_r² I_m) are armature,
     set from code: the URDF has no element for them. Motor 1 sits on the fixed base and
     does not enter the dynamics. -->
<robot name="two_link">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="50"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/>
    </inertial>
  </link>
  <link name="motor2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="50"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="theta1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" velocity="3" effort="5000"/>
  </joint>
  <joint name="motor2_mount" type="fixed">
    <parent link="link1"/>
    <child link="motor2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="theta2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" velocity="3" effort="5000"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
