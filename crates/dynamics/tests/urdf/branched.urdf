<?xml version="1.0"?>
<!-- A branched tree: a mast and a torso on the base, two arms and a welded head on the
     torso. Joint names are chosen so that name order and document order differ:
       by joint name (Pinocchio): b_mast, waist, a_right_shoulder, a_right_slide,
                                  z_left_shoulder, z_left_elbow
       by document order:         waist, z_left_shoulder, z_left_elbow, a_right_shoulder,
                                  a_right_slide, b_mast -->
<robot name="branched">
  <link name="base"/>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="left_upper">
    <inertial>
      <origin xyz="0 0.15 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.004" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="left_fore">
    <inertial>
      <origin xyz="0 0.12 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="right_upper">
    <inertial>
      <origin xyz="0 -0.15 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="right_fore">
    <inertial>
      <origin xyz="0 -0.1 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="mast">
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="waist" type="revolute">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="200"/>
  </joint>
  <joint name="z_left_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="left_upper"/>
    <origin xyz="0 0.2 0.4" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="100"/>
  </joint>
  <joint name="z_left_elbow" type="revolute">
    <parent link="left_upper"/>
    <child link="left_fore"/>
    <origin xyz="0 0.3 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="2" effort="50"/>
  </joint>
  <joint name="m_head_mount" type="fixed">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.3"/>
  </joint>
  <joint name="a_right_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="right_upper"/>
    <origin xyz="0 -0.2 0.4" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="100"/>
  </joint>
  <joint name="a_right_slide" type="prismatic">
    <parent link="right_upper"/>
    <child link="right_fore"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.2" velocity="0.5" effort="100"/>
  </joint>
  <joint name="b_mast" type="revolute">
    <parent link="base"/>
    <child link="mast"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="20"/>
  </joint>
</robot>
