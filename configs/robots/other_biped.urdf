<?xml version="1.0"?>
<!-- A small planar walker with arms, written by hand (not by armswing-export).
     REP 103 axes: x forward, z up, hinges about y. It stands straight at the zero
     configuration. 29 kg: pelvis-and-torso 14 kg with a 2 kg head on a fixed joint,
     thighs 3.2 kg, shanks 1.6 kg, feet 0.5 kg, arms 1.2 kg. -->
<robot name="other_biped">
  <link name="pelvis">
    <inertial>
      <origin xyz="0.005 0 0.18" rpy="0 0 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.40" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.10"/>
    </inertial>
    <visual><origin xyz="0 0 0.21"/><geometry><box size="0.12 0.26 0.42"/></geometry></visual>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.010" ixy="0" ixz="0" iyy="0.010" iyz="0" izz="0.008"/>
    </inertial>
    <visual><geometry><box size="0.16 0.16 0.18"/></geometry></visual>
  </link>
  <joint name="neck" type="fixed">
    <parent link="pelvis"/>
    <child link="head"/>
    <origin xyz="-0.035 0 0.52" rpy="0 0 0"/>
  </joint>

  <!-- left leg: hinges about +y -->
  <link name="thigh_left">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 1.5707963267948966"/>
      <mass value="3.2"/>
      <inertia ixx="0.034" ixy="0" ixz="0" iyy="0.010" iyz="0" izz="0.036"/>
    </inertial>
    <visual><origin xyz="0 0 -0.17"/><geometry><cylinder radius="0.04" length="0.34"/></geometry></visual>
  </link>
  <joint name="hip_pitch_left" type="revolute">
    <parent link="pelvis"/>
    <child link="thigh_left"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.8" effort="120" velocity="10"/>
  </joint>
  <link name="shank_left">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.016" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.002"/>
    </inertial>
    <visual><origin xyz="0 0 -0.165"/><geometry><cylinder radius="0.03" length="0.33"/></geometry></visual>
  </link>
  <joint name="knee_left" type="revolute">
    <parent link="thigh_left"/>
    <child link="shank_left"/>
    <origin xyz="0 0 -0.34" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="120" velocity="10"/>
  </joint>
  <link name="sole_left">
    <inertial>
      <origin xyz="0.03 0 -0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0011"/>
    </inertial>
    <collision><origin xyz="0.04 0 -0.0275"/><geometry><box size="0.18 0.07 0.055"/></geometry></collision>
  </link>
  <joint name="ankle_left" type="revolute">
    <parent link="shank_left"/>
    <child link="sole_left"/>
    <origin xyz="0 0 -0.33" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="120" velocity="10"/>
  </joint>

  <!-- right leg: hinges about -y -->
  <link name="thigh_right">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 1.5707963267948966"/>
      <mass value="3.2"/>
      <inertia ixx="0.034" ixy="0" ixz="0" iyy="0.010" iyz="0" izz="0.036"/>
    </inertial>
    <visual><origin xyz="0 0 -0.17"/><geometry><cylinder radius="0.04" length="0.34"/></geometry></visual>
  </link>
  <joint name="hip_pitch_right" type="continuous">
    <parent link="pelvis"/>
    <child link="thigh_right"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <link name="shank_right">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.016" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.002"/>
    </inertial>
    <visual><origin xyz="0 0 -0.165"/><geometry><cylinder radius="0.03" length="0.33"/></geometry></visual>
  </link>
  <joint name="knee_right" type="continuous">
    <parent link="thigh_right"/>
    <child link="shank_right"/>
    <origin xyz="0 0 -0.34" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <link name="sole_right">
    <inertial>
      <origin xyz="0.03 0 -0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0011"/>
    </inertial>
    <collision><origin xyz="0.04 0 -0.0275"/><geometry><box size="0.18 0.07 0.055"/></geometry></collision>
  </link>
  <joint name="ankle_right" type="continuous">
    <parent link="shank_right"/>
    <child link="sole_right"/>
    <origin xyz="0 0 -0.33" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>

  <!-- arms from the shoulders, 0.42 m above the hips -->
  <link name="upper_limb_a">
    <inertial>
      <origin xyz="0 0 -0.20" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.021" ixy="0" ixz="0" iyy="0.020" iyz="0" izz="0.002"/>
    </inertial>
    <visual><origin xyz="0 0 -0.24"/><geometry><cylinder radius="0.03" length="0.48"/></geometry></visual>
  </link>
  <joint name="shoulder_a" type="continuous">
    <parent link="pelvis"/>
    <child link="upper_limb_a"/>
    <origin xyz="0 0.17 0.42" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="upper_limb_b">
    <inertial>
      <origin xyz="0 0 -0.20" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.021" ixy="0" ixz="0" iyy="0.020" iyz="0" izz="0.002"/>
    </inertial>
    <visual><origin xyz="0 0 -0.24"/><geometry><cylinder radius="0.03" length="0.48"/></geometry></visual>
  </link>
  <joint name="shoulder_b" type="continuous">
    <parent link="pelvis"/>
    <child link="upper_limb_b"/>
    <origin xyz="0 -0.17 0.42" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
