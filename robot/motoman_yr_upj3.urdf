<?xml version="1.0"?>
<!--
  MOTOMAN YR-UPJ3-B00 (MOTOMAN-UPJ), six-axis, 3 kg payload: the patwin digital twin's model.
  Standard URDF only (loads unchanged in ROS urdfdom, Pinocchio, MuJoCo). Where every number comes
  from is in README.md beside this file. Data without a standard URDF tag (torque constants, rotor
  inertias, current limits, encoder resolution) is in motors.json; named postures in postures.json.
  Frames: all link frames are parallel to base_link at the zero posture (x forward, z up); Yaskawa
  axis convention S +z, L +y, U -y, R -x, B -y, T -x. Zero posture: upper arm vertical, forearm
  horizontal along +x. Lengths: L axis 0.205 m above the S origin (on the mounting surface), upper
  arm 0.27 m, forearm 0.09 m from the U axis to the wrist centre (R, B, T meet), flange 0.063 m
  beyond the wrist centre. tool0 follows ROS-Industrial: z out of the flange, x up at zero.
  Inertials: RV-2SQ link masses scaled by 0.4 (links 1-2) and 0.2 (links 3-6), tensors of solid
  primitives. Dynamics: viscous damping and Coulomb friction = 0.3 x mean(RV-2SQ, TX40).
-->
<robot name="motoman_yr_upj3">
  <!-- fixed base (not simulated dynamically): solid cylinder r 0.08 m, h 0.09 m -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.006825" ixy="0" ixz="0" iyy="0.006825" iyz="0" izz="0.0096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.09"/></geometry>
      <material name="base_link_grey_0"><color rgba="0.35 0.35 0.38 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.09"/></geometry>
    </collision>
  </link>
  <!-- S turret: RV-2SQ link 1 (4 kg) x 0.4 = 1.6 kg; inertia of a solid cylinder r 0.065 m, h 0.12 m about its centre -->
  <link name="link_1_s">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00361" ixy="0" ixz="0" iyy="0.00361" iyz="0" izz="0.00338"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.09"/></geometry>
      <material name="link_1_s_blue_0"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.09"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.205" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
      <material name="link_1_s_blue_1"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.205" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
    </collision>
  </link>
  <!-- upper arm: RV-2SQ link 2 (5.3 kg) x 0.4 = 2.12 kg; solid box 0.06 x 0.06 x 0.25 m -->
  <link name="link_2_l">
    <inertial>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <mass value="2.12"/>
      <inertia ixx="0.0116777" ixy="0" ixz="0" iyy="0.0116777" iyz="0" izz="0.001272"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><box size="0.05 0.06 0.22"/></geometry>
      <material name="link_2_l_blue_0"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><box size="0.05 0.06 0.22"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="link_2_l_blue_1"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.27" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
      <material name="link_2_l_blue_2"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.27" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
    </collision>
  </link>
  <!-- U housing + forearm: RV-2SQ link 3 (4.1 kg) x 0.2 = 0.82 kg; solid cylinder r 0.04 m, l 0.07 m along y -->
  <link name="link_3_u">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.000662833" ixy="0" ixz="0" iyy="0.000656" iyz="0" izz="0.000662833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="link_3_u_blue_0"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
      <material name="link_3_u_blue_1"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </collision>
  </link>
  <!-- R: RV-2SQ link 4 (2.8 kg) x 0.2 = 0.56 kg; solid cylinder r 0.025 m, l 0.03 m along x -->
  <link name="link_4_r">
    <inertial>
      <origin xyz="-0.025 0 0" rpy="0 0 0"/>
      <mass value="0.56"/>
      <inertia ixx="0.000175" ixy="0" ixz="0" iyy="0.0001295" iyz="0" izz="0.0001295"/>
    </inertial>
    <visual>
      <origin xyz="-0.025 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
      <material name="link_4_r_silver_0"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.025 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.03"/></geometry>
    </collision>
  </link>
  <!-- B: RV-2SQ link 5 (0.8 kg) x 0.2 = 0.16 kg; solid cylinder r 0.022 m, l 0.05 m along y -->
  <link name="link_5_b">
    <inertial>
      <origin xyz="0.012 0 0" rpy="0 0 0"/>
      <mass value="0.16"/>
      <inertia ixx="5.26933e-05" ixy="0" ixz="0" iyy="3.872e-05" iyz="0" izz="5.26933e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.022" length="0.05"/></geometry>
      <material name="link_5_b_blue_0"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.022" length="0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.04"/></geometry>
      <material name="link_5_b_blue_1"><color rgba="0.12 0.35 0.72 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.04"/></geometry>
    </collision>
  </link>
  <!-- T flange: RV-2SQ link 6 (0.7 kg) x 0.2 = 0.14 kg; solid disc r 0.025 m, t 0.018 m along x -->
  <link name="link_6_t">
    <inertial>
      <origin xyz="0.054 0 0" rpy="0 0 0"/>
      <mass value="0.14"/>
      <inertia ixx="4.375e-05" ixy="0" ixz="0" iyy="2.5655e-05" iyz="0" izz="2.5655e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.054 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.018"/></geometry>
      <material name="link_6_t_grey_0"><color rgba="0.35 0.35 0.38 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.054 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.018"/></geometry>
    </collision>
  </link>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="joint_1_s" type="revolute">
    <parent link="base_link"/>
    <child link="link_1_s"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803" upper="2.792526803" effort="135.94" velocity="2.792526803"/>
    <dynamics damping="1.92" friction="1.5"/>
  </joint>
  <joint name="joint_2_l" type="revolute">
    <parent link="link_1_s"/>
    <child link="link_2_l"/>
    <origin xyz="0 0 0.205" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796327" upper="1.919862177" effort="85" velocity="2.268928028"/>
    <dynamics damping="2.85" friction="2.4"/>
  </joint>
  <joint name="joint_3_u" type="revolute">
    <parent link="link_2_l"/>
    <child link="link_3_u"/>
    <origin xyz="0 0 0.27" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981634" upper="3.665191429" effort="15.23" velocity="3.490658504"/>
    <dynamics damping="0.91" friction="0.3"/>
  </joint>
  <joint name="joint_4_r" type="revolute">
    <parent link="link_3_u"/>
    <child link="link_4_r"/>
    <origin xyz="0.09 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="4.8" velocity="5.235987756"/>
    <dynamics damping="0.36" friction="0.62"/>
  </joint>
  <joint name="joint_5_b" type="revolute">
    <parent link="link_4_r"/>
    <child link="link_5_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.268928028" upper="2.268928028" effort="4.8" velocity="6.981317008"/>
    <dynamics damping="0.49" friction="0.86"/>
  </joint>
  <joint name="joint_6_t" type="revolute">
    <parent link="link_5_b"/>
    <child link="link_6_t"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="3" velocity="8.72664626"/>
    <dynamics damping="0.24" friction="0.35"/>
  </joint>
  <joint name="joint_6_t-flange" type="fixed">
    <parent link="link_6_t"/>
    <child link="flange"/>
    <origin xyz="0.063 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="3.141592653589793 -1.5707963267948966 0"/>
  </joint>
  <transmission name="joint_1_s_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_1_s">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_1_s_motor">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>192</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="joint_2_l_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_2_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_2_l_motor">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>120</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="joint_3_u_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_3_u">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_3_u_motor">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>80</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="joint_4_r_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_4_r">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_4_r_motor">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>80</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="joint_5_b_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_5_b">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_5_b_motor">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>80</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="joint_6_t_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_6_t">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_6_t_motor">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>50</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
