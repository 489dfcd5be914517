<?xml version="1.0"?>
<!--
  Mitsubishi PA10-7C, 7 revolute joints (S1 S2 S3 E1 E2 W1 W2) and a fixed tool point.
  Kinematics, limits and masses from shared/README.md section 2 (the variant that fits
  Liu, Hu & Wang 2007's obstacle data: 0.317 / 0.45 / 0.48 / 0.07 m).
  Inertias: solid cylinders of the link's mass, radius and length (plausible, not measured).
  Collision: capsules along each link (upper arm r 0.06, forearm r 0.05, hand r 0.04),
  base cylinder r 0.115, h 0.2; the S2, E1 and W1 joint housings are capsules across
  their joint axes, as long (0.16 / 0.13 / 0.10 m) and as wide (r 0.075 / 0.06 / 0.045)
  as the cylinders they replace, drawn and colliding alike (a capsule has no flat edge,
  where eq. (5)'s clearance rate would jump). Link visuals are cylinders, inside their
  collision capsules; the housings are drawn as their capsules (`<capsule>` is an
  extension of URDF that urdf-rs reads; viewers that know only the standard shapes skip
  the housings and the collision capsules).
-->
<robot name="pa10_7c">
  <material name="pa10_white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="pa10_blue"><color rgba="0.20 0.35 0.70 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="3.04"/>
      <inertia ixx="0.0202" ixy="0" ixz="0" iyy="0.0202" iyz="0" izz="0.0201"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1"/>
      <geometry><cylinder radius="0.115" length="0.2"/></geometry>
      <material name="pa10_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1"/>
      <geometry><cylinder radius="0.115" length="0.2"/></geometry>
    </collision>
  </link>

  <!-- moved by S1: the shoulder column between the base and the S2 axis -->
  <link name="S1_link">
    <inertial>
      <origin xyz="0 0 0.26"/>
      <mass value="9.78"/>
      <inertia ixx="0.0307" ixy="0" ixz="0" iyy="0.0307" iyz="0" izz="0.0396"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2585"/>
      <geometry><cylinder radius="0.09" length="0.117"/></geometry>
      <material name="pa10_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.2585"/>
      <geometry><cylinder radius="0.09" length="0.117"/></geometry>
    </collision>
  </link>

  <!-- moved by S2: the shoulder housing around the S2 axis -->
  <link name="S2_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="8.41"/>
      <inertia ixx="0.0290" ixy="0" ixz="0" iyy="0.0290" iyz="0" izz="0.0151"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.075" length="0.01"/></geometry>
      <material name="pa10_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.075" length="0.01"/></geometry>
    </collision>
  </link>

  <!-- moved by S3: the upper arm, shoulder to elbow (0.45 m) -->
  <link name="S3_link">
    <inertial>
      <origin xyz="0 0 0.225"/>
      <mass value="3.52"/>
      <inertia ixx="0.0626" ixy="0" ixz="0" iyy="0.0626" iyz="0" izz="0.0063"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.225"/>
      <geometry><cylinder radius="0.06" length="0.45"/></geometry>
      <material name="pa10_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.225"/>
      <geometry><capsule radius="0.06" length="0.45"/></geometry>
    </collision>
  </link>

  <!-- moved by E1: the elbow housing -->
  <link name="E1_link">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="4.31"/>
      <inertia ixx="0.0062" ixy="0" ixz="0" iyy="0.0062" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.06" length="0.01"/></geometry>
      <material name="pa10_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.06" length="0.01"/></geometry>
    </collision>
  </link>

  <!-- moved by E2: the forearm, elbow to wrist (0.48 m) -->
  <link name="E2_link">
    <inertial>
      <origin xyz="0 0 0.24"/>
      <mass value="3.45"/>
      <inertia ixx="0.0684" ixy="0" ixz="0" iyy="0.0684" iyz="0" izz="0.0043"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.24"/>
      <geometry><cylinder radius="0.05" length="0.48"/></geometry>
      <material name="pa10_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.24"/>
      <geometry><capsule radius="0.05" length="0.48"/></geometry>
    </collision>
  </link>

  <!-- moved by W1: the wrist housing -->
  <link name="W1_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.46"/>
      <inertia ixx="0.0011" ixy="0" ixz="0" iyy="0.0011" iyz="0" izz="0.0012"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.045" length="0.01"/></geometry>
      <material name="pa10_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.045" length="0.01"/></geometry>
    </collision>
  </link>

  <!-- moved by W2: the hand, wrist to tool point (0.07 m) -->
  <link name="W2_link">
    <inertial>
      <origin xyz="0 0 0.035"/>
      <mass value="0.24"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="pa10_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.035"/>
      <geometry><capsule radius="0.04" length="0.07"/></geometry>
    </collision>
  </link>

  <link name="tool">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="pa10_blue"/>
    </visual>
  </link>

  <joint name="S1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="S1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0892" upper="3.0892" velocity="1.0" effort="158"/>
  </joint>
  <joint name="S2" type="revolute">
    <origin xyz="0 0 0.317" rpy="0 0 0"/>
    <parent link="S1_link"/>
    <child link="S2_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6406" upper="1.6406" velocity="1.0" effort="158"/>
  </joint>
  <joint name="S3" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="S2_link"/>
    <child link="S3_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0369" upper="3.0369" velocity="2.0" effort="68"/>
  </joint>
  <joint name="E1" type="revolute">
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <parent link="S3_link"/>
    <child link="E1_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3911" upper="2.3911" velocity="2.0" effort="68"/>
  </joint>
  <joint name="E2" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="E1_link"/>
    <child link="E2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.4506" upper="4.4506" velocity="6.2832" effort="17"/>
  </joint>
  <joint name="W1" type="revolute">
    <origin xyz="0 0 0.48" rpy="0 0 0"/>
    <parent link="E2_link"/>
    <child link="W1_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8798" upper="2.8798" velocity="6.2832" effort="17"/>
  </joint>
  <joint name="W2" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="W1_link"/>
    <child link="W2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.4506" upper="4.4506" velocity="6.2832" effort="17"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <parent link="W2_link"/>
    <child link="tool"/>
  </joint>
</robot>
