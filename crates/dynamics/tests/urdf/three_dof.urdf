<?xml version="1.0"?>
<!-- A spatial 3-DOF arm with full (off-diagonal) inertias, a tilted joint axis, a joint
     axis along -y, a continuous wrist and a welded tool with mass. Damping and friction
     are set to check that they are read. -->
<robot name="three_dof">
  <link name="base">
    <inertial>
      <mass value="3"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="shoulder">
    <inertial>
      <origin xyz="0.01 -0.02 0.1" rpy="0.1 0.2 0.3"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.03"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.2 0.01 0.02" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0.0005" iyy="0.06" iyz="-0.0007" izz="0.055"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0 -0.01" rpy="0 0.3 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.008" ixy="0" ixz="0.0004" iyy="0.03" iyz="0" izz="0.028"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2" effort="100"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0.02 0.05 0.15" rpy="0.2 -0.1 0.4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.8" upper="1.8" velocity="2" effort="100"/>
    <dynamics damping="0.4" friction="0.1"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.5"/>
    <axis xyz="0 0.6 0.8"/>
    <limit velocity="3" effort="50"/>
    <dynamics damping="0.3"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>
</robot>
