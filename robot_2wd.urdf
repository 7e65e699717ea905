<?xml version="1.0"?>
<!--
  terrasim 2WD variant of the Ray et al. prototype: two driven front wheels
  and a rear ball caster (hard rubber) instead of the 4WD rear unit. The
  paper does not say which end carries the caster; the 4WD unit mounts at the
  back, so we take a rear caster (docs/PAPER.md).

  Totals: mass 10 kg, yaw inertia 0.24 kg m^2 about the CoM, track 0.44 m,
  front axle to caster 0.35 m, wheels as in robot.urdf.
  Mass split: base_link 8.8 kg at x = +0.052273, z = +0.02; two wheels
  0.5 kg at (0.175, +-0.22, 0); caster ball 0.2 kg at (-0.175, 0, -0.035).
  Whole-robot CoM at x = +0.06 (8.8 * 0.052273 + 1.0 * 0.175 - 0.2 * 0.175
  = 0.6 = 10 * 0.06), so the driven axle carries 67 % of the weight (a
  caster robot keeps most load on its driven wheels). Chassis izz = 0.24 -
  wheels 0.067625 - caster 0.011173 - offset 0.000526 = 0.160677 kg m^2;
  ixx, iyy box-scaled as in robot.urdf.
-->
<robot name="terrasim_2wd">
  <link name="base_link">
    <inertial>
      <origin xyz="0.0522727 0 0.02" rpy="0 0 0"/>
      <mass value="8.8"/>
      <inertia ixx="0.0590897" ixy="0" ixz="0" iyy="0.1100524" iyz="0" izz="0.1606765"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.5 0.36 0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.5 0.36 0.1"/></geometry>
    </collision>
  </link>

  <link name="caster">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.000128" ixy="0" ixz="0" iyy="0.000128" iyz="0" izz="0.000128"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.04"/></geometry>
    </visual>
    <collision>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.175 0 -0.035" rpy="0 0 0"/>
  </joint>

  <link name="front_left_wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.075" length="0.076"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.075" length="0.076"/></geometry>
    </collision>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_left_wheel"/>
    <origin xyz="0.175 0.22 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="front_right_wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.075" length="0.076"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.075" length="0.076"/></geometry>
    </collision>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_right_wheel"/>
    <origin xyz="0.175 -0.22 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>


  <!-- terrasim data: as robot.urdf (same wheels, tyres and motors); the
       caster is a hard-rubber ball, rolling resistance 0.03. -->
  <terrasim>
    <tyre radial_stiffness="30000" radial_damping="300" relaxation_length="0.02"
          lateral_relaxation_length="0.02" rolling_resistance="0.015"
          low_speed_damping="150" low_speed="0.5" slices="3"
          slip_speed_floor="0.01" rolling_speed="0.05"/>
    <motor stall_torque="1.946" no_load_speed="155" torque_limit="1.946"/>
    <drive viscous_damping="1e-4" yaw_damping="0"/>
    <wheel joint="front_left_wheel_joint" driven="true"/>
    <wheel joint="front_right_wheel_joint" driven="true"/>
    <caster link="caster" rolling_resistance="0.03"/>
  </terrasim>
</robot>
