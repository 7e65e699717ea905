<?xml version="1.0"?>
<!--
  terrasim 4WD prototype of Ray et al., IMECE2006-13435 (Table I values).

  Totals: mass 10 kg, yaw inertia 0.24 kg m^2 about the CoM, track 0.44 m,
  wheelbase 0.35 m, wheel radius 0.075 m, width 0.076 m, wheel spin inertia
  0.005 kg m^2 (it includes reflected motor inertia, more than a 0.5 kg wheel
  alone can have).

  Mass split (the paper gives only totals; Lf, Lr are our choice: Lf = Lr):
    base_link (chassis, motors, battery)  7.5 kg, CoM at x = +0.011667, z = +0.02
    rear_unit (axle housing)              0.5 kg, at the pivot (x = -0.175)
    four wheels                           0.5 kg each, at (+-0.175, +-0.22, 0)
  The chassis CoM sits 11.7 mm forward so the whole robot's CoM lies at mid
  wheelbase (x = 0): 7.5 * 0.011667 + 1.0 * 0.175 - 1.5 * 0.175 = 0, hence
  equal static axle loads. Chassis izz = 0.24 - (wheels 0.17005 + rear unit
  0.023379 + chassis offset 0.001021) = 0.04555 kg m^2; its ixx, iyy are the
  box values of a 7.5 kg 0.50 x 0.44 x 0.10 m box scaled by the same factor
  (mass concentrated towards the middle, as the battery is).
  tests/urdf_errors.rs (shipped_robots_match_the_paper) checks mass, CoM and
  yaw inertia of the loaded model.

  Frames: base_link on the axle line at mid wheelbase, x forward, y left, z up
  (REP-103); wheel joints turn about +y (positive spin drives forward).
-->
<robot name="terrasim_4wd">
  <link name="base_link">
    <inertial>
      <origin xyz="0.0116667 0 0.02" rpy="0 0 0"/>
      <mass value="7.5"/>
      <inertia ixx="0.0209215" ixy="0" ixz="0" iyy="0.0267162" iyz="0" izz="0.0455500"/>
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

  <!-- Passive roll pivot of the rear two-wheel unit: a hollow bushing in the
       middle of the back end, +-60 deg, light damping. -->
  <joint name="rear_pivot" type="revolute">
    <parent link="base_link"/>
    <child link="rear_unit"/>
    <origin xyz="-0.175 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="0" velocity="100"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="rear_unit">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0080667" ixy="0" ixz="0" iyy="0.000233333" iyz="0" izz="0.0080667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.02" length="0.36"/></geometry>
    </visual>
  </link>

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

  <link name="rear_left_wheel">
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
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="rear_unit"/>
    <child link="rear_left_wheel"/>
    <origin xyz="0 0.22 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="rear_right_wheel">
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
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="rear_unit"/>
    <child link="rear_right_wheel"/>
    <origin xyz="0 -0.22 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <!-- Robot data URDF cannot hold, read by terrasim (other tools ignore it).
       tyre: 6" x 3" hard rubber with foam insert. radial_stiffness 30 kN/m
         (0.8 mm static deflection at 24.5 N), radial_damping 300 N s/m
         (damping ratio ~0.55 on a 2.5 kg corner; without it the stiff
         radial spring rings at 1 ms steps, as measured on the first plant), relaxation lengths 2 cm (~1/4 of the radius,
         the usual order for solid tyres), rolling resistance 0.015 (hard
         rubber on a hard floor; a Coulomb torque on the spin, static at
         rest, on any ground), low-speed damping of the tyre deflection
         150 N s/m below 0.5 m/s (keeps the relaxation spring from ringing at
         standstill), 3 lateral slices; the slip lag's rate never falls below
         that of 0.01 m/s (relaxation 2 s at rest: a tyre deflection that
         holds the robot), and the direction of travel builds up over
         0.05 m/s (tanh of the mean hub and rim speed: the soil's
         direction-dependent shear and the caster's drag fade to 0 at rest
         rather than chatter).
       motor: 24 V BLDC with 3:1 planetary gearhead, at the wheel: the paper's
         peak-efficiency point 0.27 N m at 1275 rpm (133.5 rad/s) lies on a
         full-voltage line with no-load speed 155 rad/s (11.6 m/s, above
         Table III's 11.2 m/s peaks): stall = 0.27 * 155 / (155 - 133.5)
         = 1.946 N m (>= the 1.75 N m of the clay maneuver). Current limit
         1.946 N m (the line itself).
       drive: viscous drivetrain damping b = 1e-4 N m s/rad (0.013 N m at top
         speed, a few % of the rated torque), yaw damping Mres = 0 (the 3D
         tyre forces resist yaw themselves; the planar reference adds it). -->
  <terrasim>
    <tyre radial_stiffness="30000" radial_damping="300" relaxation_length="0.02"
          lateral_relaxation_length="0.02" rolling_resistance="0.015"
          low_speed_damping="150" low_speed="0.5" slices="3"
          slip_speed_floor="0.01" rolling_speed="0.05"/>
    <motor stall_torque="1.946" no_load_speed="155" torque_limit="1.946"/>
    <drive viscous_damping="1e-4" yaw_damping="0"/>
    <wheel joint="front_left_wheel_joint" driven="true"/>
    <wheel joint="front_right_wheel_joint" driven="true"/>
    <wheel joint="rear_left_wheel_joint" driven="true"/>
    <wheel joint="rear_right_wheel_joint" driven="true"/>
    <pivot joint="rear_pivot"/>
  </terrasim>
</robot>
