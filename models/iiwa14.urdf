<?xml version="1.0"?>
<!--
  iiwa14.urdf : KUKA LBR iiwa 14 (7 joints), for Drake.

  From Drake's public model repository RobotLocomotion/models, file
  iiwa_description/urdf/iiwa14_primitive_collision.urdf at commit
  4723170e1c8e (generated there by xacro from
  iiwa14_primitive_collision.urdf.xacro; originally from iiwa_stack, BSD:
  see LICENSE.iiwa_description next to this file). Every kinematic, inertial,
  limit, damping and transmission number below is that file's, unchanged
  (the published numbers; no inertia was tuned).

  DEVIATION (every change with respect to that file):
    * Visual meshes stripped: the file's <visual> elements referenced glTF
      meshes under package://drake_models/ (1.5 MB with their .bin
      buffers, and the remote package drake_models, which is not fetched here). Each link
      instead gets visual copies of its collision primitives (colour Orange,
      or Grey for iiwa_link_0 and iiwa_link_7), for the replay page.
    * Collision meshes replaced: iiwa_link_6 and iiwa_link_7 used the meshes
      collision/link_6.obj (356 kB) and collision/link_7.obj (1.2 MB); each
      is replaced by the sphere the same repository's
      iiwa14_spheres_collision.urdf gives that link (numbers copied). The
      other links keep the file's cylinders.
    * <self_collision_checking> (iiwa_link_0's capsule; Drake ignores it) and
      the <gazebo> elements (Gazebo plugin, materials, mu1/mu2) removed.
    * Kept: the <transmission> elements, whose drake:gear_ratio and
      drake:rotor_inertia give each joint a reflected rotor inertia
      (gear_ratio^2 * rotor_inertia: 3.38 kg*m^2 on joints 1-4, 1.32 on 5,
      1.16 on 6-7) that Drake adds to the mass matrix; the
      drake:collision_filter_group of the wrist; the <frame> iiwa_frame_ee.
    * The root link "base" is welded to the world by the Python code (the
      file has no world joint).

  Reference numbers (pydrake 1.51.1, checked in tests/test_model_files.py):
  total mass 30.61 kg; Drake's gravity generalized force tau_g(q)
  (CalcGravityGeneralizedForces; the holding torque is -tau_g) at q = 0.5 rad
  on every joint = [0, 29.2, 2.69, 0.42, -0.21, 0.40, 0] N*m.
-->
<robot xmlns:drake="http://drake.mit.edu" xmlns:xacro="http://www.ros.org/wiki/xacro" name="iiwa14">
  <!-- Import Rviz colors -->
  <material name="Black">
    <color rgba="0.0 0.0 0.0 1.0"/>
  </material>
  <material name="Blue">
    <color rgba="0.0 0.0 0.8 1.0"/>
  </material>
  <material name="Green">
    <color rgba="0.0 0.8 0.0 1.0"/>
  </material>
  <material name="Grey">
    <color rgba="0.4 0.4 0.4 1.0"/>
  </material>
  <material name="Silver">
    <color rgba="0.6 0.6 0.6 1.0"/>
  </material>
  <material name="Orange">
    <color rgba="1.0 0.423529411765 0.0392156862745 1.0"/>
  </material>
  <material name="Brown">
    <color rgba="0.870588235294 0.811764705882 0.764705882353 1.0"/>
  </material>
  <material name="Red">
    <color rgba="0.8 0.0 0.0 1.0"/>
  </material>
  <material name="White">
    <color rgba="1.0 1.0 1.0 1.0"/>
  </material>
  <!-- Defines a base link that will serve as the model's root. -->
  <link name="base"/>
  <!--joint between {parent} and link_0-->
  <joint name="iiwa_base_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="base"/>
    <child link="iiwa_link_0"/>
  </joint>
  <link name="iiwa_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.1 0 0.07"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="-0.015 0 0.07"/>
      <geometry>
        <cylinder length="0.17" radius="0.139"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="-0.015 0 0.07"/>
      <geometry>
        <cylinder length="0.17" radius="0.139"/>
      </geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <!-- joint between link_0 and link_1 -->
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin rpy="0 0 0" xyz="0 0 0.1575"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="8.57" effort="320" lower="-2.96705972839" upper="2.96705972839" velocity="1.4835298641951802"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_1">
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.03 0.12"/>
      <mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0 -0.014 0.14"/>
      <geometry>
        <cylinder length="0.29" radius="0.101"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0 -0.014 0.14"/>
      <geometry>
        <cylinder length="0.29" radius="0.101"/>
      </geometry>
      <material name="Orange"/>
    </visual>
  </link>
  <!-- joint between link_1 and link_2 -->
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin rpy="1.570796326794897   0 3.141592653589793" xyz="0 0 0.2025"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="8.57" effort="320" lower="-2.09439510239" upper="2.09439510239" velocity="1.4835298641951802"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0003 0.059 0.042"/>
      <mass value="6.35"/>
      <!-- 3.95 kuka CAD value-->
      <!--4 Original Drake URDF value-->
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.0304"/>
    </inertial>
    <collision>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.035"/>
      <geometry>
        <cylinder length="0.29" radius="0.101"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.035"/>
      <geometry>
        <cylinder length="0.29" radius="0.101"/>
      </geometry>
      <material name="Orange"/>
    </visual>
  </link>
  <!-- joint between link_2 and link_3 -->
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin rpy="1.570796326794897 0 3.141592653589793" xyz="0 0.2045 0"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="8.74" effort="176" lower="-2.96705972839" upper="2.96705972839" velocity="1.7453292519943295"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_3">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.03 0.13"/>
      <mass value="3.5"/>
      <!--3.18 kuka CAD value-->
      <!--3 Original Drake URDF value-->
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0 0.025 0.137"/>
      <geometry>
        <cylinder length="0.29" radius="0.092"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0 0.025 0.137"/>
      <geometry>
        <cylinder length="0.29" radius="0.092"/>
      </geometry>
      <material name="Orange"/>
    </visual>
  </link>
  <!-- joint between link_3 and link_4 -->
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin rpy="1.570796326794897 0 0" xyz="0 0 0.2155"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="11.36" effort="176" lower="-2.09439510239" upper="2.09439510239" velocity="1.3089969389957472"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_4">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.067 0.034"/>
      <mass value="3.5"/>
      <!--2.74 kuka CAD value-->
      <!--2.7 Original Drake URDF value-->
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.0164"/>
    </inertial>
    <collision>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.025"/>
      <geometry>
        <cylinder length="0.25" radius="0.092"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.025"/>
      <geometry>
        <cylinder length="0.25" radius="0.092"/>
      </geometry>
      <material name="Orange"/>
    </visual>
  </link>
  <!-- joint between link_4 and link_5 -->
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin rpy="-1.570796326794897 3.141592653589793 0" xyz="0 0.1845 0"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="12.23" effort="110" lower="-2.96705972839" upper="2.96705972839" velocity="2.2689280275926285"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_5">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0001 0.021 0.076"/>
      <mass value="3.5"/>
      <!--1.69 kuka CAD value-->
      <!--1.7 Original Drake URDF value-->
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/>
    </inertial>
    <collision>
      <origin rpy="-0.3 0 0" xyz="0 0.03 0.13"/>
      <geometry>
        <cylinder length="0.29" radius="0.07"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="-0.3 0 0" xyz="0 0.03 0.13"/>
      <geometry>
        <cylinder length="0.29" radius="0.07"/>
      </geometry>
      <material name="Orange"/>
    </visual>
  </link>
  <!-- joint between link_5 and link_6 -->
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin rpy="1.570796326794897 0 0" xyz="0 0 0.2155"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="15.72" effort="40" lower="-2.09439510239" upper="2.09439510239" velocity="2.356194490192345"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_6">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.0006 0.0004"/>
      <mass value="1.8"/>
      <!--1.8 kuka CAD value-->
      <!--1.8 Original Drake URDF value-->
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
    <collision>
      <!-- DEVIATION: sphere of iiwa14_spheres_collision.urdf (was the mesh
           collision/link_6.obj, 356 kB). -->
      <origin rpy="0 0 0" xyz="-2.904627567e-018 -0.01623589495 0.00748218906"/>
      <geometry>
        <sphere radius="0.06341754633"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="-2.904627567e-018 -0.01623589495 0.00748218906"/>
      <geometry>
        <sphere radius="0.06341754633"/>
      </geometry>
      <material name="Orange"/>
    </visual>
  </link>
  <!-- joint between link_6 and link_7 -->
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin rpy="-1.570796326794897 3.141592653589793 0" xyz="0 0.081 0"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="15.72" effort="40" lower="-3.05432619099" upper="3.05432619099" velocity="2.356194490192345"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_7">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <!--0.31 kuka CAD value-->
      <!--0.3 Original Drake URDF value-->
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <!-- DEVIATION: sphere of iiwa14_spheres_collision.urdf (was the mesh
           collision/link_7.obj, 1.2 MB). -->
      <origin rpy="0 0 0" xyz="-3.533832164e-019 -0.001260393754 -0.001625199191"/>
      <geometry>
        <sphere radius="0.05285650291"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="-3.533832164e-019 -0.001260393754 -0.001625199191"/>
      <geometry>
        <sphere radius="0.05285650291"/>
      </geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee_kuka"/>
    <origin rpy="3.141592653589793 3.141592653589793 3.141592653589793" xyz="0 0 0.045"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="iiwa_link_ee_kuka">
    </link>
  <joint name="tool0_joint" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin rpy="0 -1.570796326794897 0" xyz="0 0 0.045"/>
  </joint>
  <link name="iiwa_link_ee">
    </link>
  <frame link="iiwa_link_ee" name="iiwa_frame_ee" rpy="3.141592653589793 0 1.570796326794897" xyz="0.09 0 0"/>
  <drake:collision_filter_group name="iiwa_wrist">
    <drake:member link="iiwa_link_5"/>
    <drake:member link="iiwa_link_6"/>
    <drake:member link="iiwa_link_7"/>
    <drake:ignored_collision_filter_group name="iiwa_wrist"/>
  </drake:collision_filter_group>
  <transmission name="iiwa_tran_1">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_1">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_1">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0" />
      <drake:rotor_inertia value="0.0001321" />
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_2">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_2">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_2">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0" />
      <drake:rotor_inertia value="0.0001321" />
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_3">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_3">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_3">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0" />
      <drake:rotor_inertia value="0.0001321" />
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_4">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_4">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_4">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0" />
      <drake:rotor_inertia value="0.0001321" />
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_5">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_5">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_5">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0001321" />
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_6">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_6">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_6">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0" />
      <drake:rotor_inertia value="0.0000454" />
    </actuator>
  </transmission>
  <transmission name="iiwa_tran_7">
    <robotNamespace>/iiwa</robotNamespace>
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="iiwa_joint_7">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="iiwa_motor_7">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="160.0" />
      <drake:rotor_inertia value="0.0000454" />
    </actuator>
  </transmission>
</robot>
