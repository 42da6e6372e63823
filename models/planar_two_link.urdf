<?xml version="1.0"?>
<!--
  planar_two_link.urdf : two-link revolute arm moving in the horizontal plane.

  These parameters (m1 = 2.00 kg, m2 = 0.85 kg, l1 = 0.35 m, l2 = 0.31 m,
  uniform links) are an ASSUMPTION: common in this research group's two-link
  simulations but not checked against the cited paper.

  Layout
    * Root link "base": welded to the world by the Python code (no world joint
      here). Its nominal inertial below is irrelevant once it is welded.
    * joint1: base -> link1 at the base origin; joint2: link1 -> link2 at
      x = l1 on link1. Both rotate about +z (the world z axis when the base is
      welded with identity pose). Gravity is -z, so it does no work on the
      joints (gravity generalized forces are zero).
    * Type "continuous" (no position limits), no damping, no friction.
      One SimpleTransmission per joint, so Drake creates actuators joint1_motor
      and joint2_motor (in that order), effort limit 100 N*m.
    * Frame marker "tip" (massless, welded) at x = l2 on link2.

  Link inertia (each link i, length l_i, mass m_i, along its local x):
    COM at x = l_i / 2. Solid assumed: a uniform thin rectangular plate lying in
    the link's x-z plane, length l_i along x, height h = 0.04 m along z,
    negligible thickness along y. About the COM:
      ixx = m h^2 / 12,  iyy = m (l^2 + h^2) / 12,  izz = m l^2 / 12 (exact
      slender-link value, the one that matters for planar motion).
    link1: ixx = 2.00*0.04^2/12 = 2.6667e-4, iyy = 2.00*(0.35^2+0.04^2)/12
           = 0.0206833, izz = 2.00*0.35^2/12 = 0.0204167  (kg*m^2)
    link2: ixx = 0.85*0.04^2/12 = 1.1333e-4, iyy = 0.85*(0.31^2+0.04^2)/12
           = 0.0069204, izz = 0.85*0.31^2/12 = 0.0068071  (kg*m^2)
    A plate is a physically consistent body with izz exactly m l^2/12 (a solid
    cylinder of radius 0.02 would add m r^2/4 to izz). For a plate the triangle
    inequality holds with equality (iyy = ixx + izz), so to keep Drake's
    validity check robust to decimal rounding, izz is written to full double
    precision, ixx is rounded UP and iyy rounded DOWN in the 10th significant
    digit (changes of < 1e-12 kg*m^2; ixx and iyy play no role in planar
    motion).

  Collision geometry (link2 only): capsule of radius 0.02 along x covering
  x = 0 .. l2 (cylindrical part 0.27 m + two 0.02 m caps) and a sphere of
  radius 0.025 centred at the tip (x = l2), so tip contacts land on the sphere.
  The collision geometry does not follow the plate shape used for the inertia.
-->
<robot name="planar_two_link" xmlns:drake="http://drake.mit.edu">
  <material name="gray"><color rgba="0.4 0.4 0.4 1"/></material>
  <material name="blue"><color rgba="0.2 0.3 0.8 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <material name="red"><color rgba="0.8 0.1 0.1 1"/></material>

  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual name="base_visual">
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.04"/>
      </geometry>
      <material name="gray"/>
    </visual>
  </link>

  <link name="link1">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="2.00"/>
      <inertia ixx="2.666666667e-04" ixy="0" ixz="0" iyy="0.02068333333" iyz="0" izz="0.02041666666666667"/>
    </inertial>
    <visual name="link1_visual">
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.35 0.02 0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="joint1" type="continuous">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" velocity="100"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.155 0 0" rpy="0 0 0"/>
      <mass value="0.85"/>
      <inertia ixx="1.133333334e-04" ixy="0" ixz="0" iyy="0.006920416666" iyz="0" izz="0.006807083333333333"/>
    </inertial>
    <visual name="link2_visual">
      <origin xyz="0.155 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <drake:capsule radius="0.02" length="0.27"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual name="link2_visual_tip">
      <origin xyz="0.31 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="red"/>
    </visual>
    <!-- capsule along x: centre x = l2/2, axis rotated from z to x -->
    <collision name="link2_collision">
      <origin xyz="0.155 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <drake:capsule radius="0.02" length="0.27"/>
      </geometry>
    </collision>
    <collision name="link2_collision_tip">
      <origin xyz="0.31 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint2" type="continuous">
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" velocity="100"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <!-- massless frame marker at the tip of link2 (x = l2) -->
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.31 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="tip"/>
  </joint>

  <transmission name="joint1_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint1_motor">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="joint2_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint2">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint2_motor">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
