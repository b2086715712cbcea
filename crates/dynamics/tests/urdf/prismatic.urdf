<?xml version="1.0"?>
<!-- A vertical lift (prismatic along z) carrying a pendulum on a revolute joint about x. -->
<robot name="prismatic">
  <link name="base"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0.05 0 0.02" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="pendulum">
    <inertial>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="base"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1" velocity="0.5" effort="200"/>
    <dynamics damping="2.0" friction="0.5"/>
  </joint>
  <joint name="swing" type="revolute">
    <parent link="carriage"/>
    <child link="pendulum"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" velocity="3" effort="20"/>
    <dynamics damping="0.05"/>
  </joint>
</robot>
