<?xml version="1.0" encoding="utf-8"?>
<!--
  panda_arm.urdf : Franka Emika Panda arm (7 joints, no gripper), for Drake.

  From Drake's public model repository RobotLocomotion/models, file
  franka_description/urdf/panda_arm.urdf at commit 4723170e1c8e
  (there a hand-edited xacro output of franka_ros' panda_arm_hand.urdf.xacro,
  inertias from mkrizmancic/franka_gazebo; Apache-2.0: see
  LICENSE.franka_description next to this file). Every kinematic, inertial,
  limit and transmission number below is that file's, unchanged (the
  published numbers; no inertia was tuned). The file gives no joint damping
  (Drake: 0).

  DEVIATION (every change with respect to that file):
    * Visual meshes stripped: the file's <visual> elements referenced glTF
      meshes with PNG/KTX2 textures under package://drake_models/ (14.6 MB for the
      arm's links). Each link instead gets visual copies of its
      collision spheres (material panda_white, added), for the replay page.
    * Kept: the collision spheres (the file's collision geometry is spheres,
      not meshes), the <transmission> elements (drake:gear_ratio 100 and
      drake:rotor_inertia: a reflected rotor inertia of 0.61, 0.61, 0.46,
      0.46, 0.21, 0.21, 0.21 kg*m^2 that Drake adds to the mass matrix) and
      the drake:collision_filter_groups.
    * The root link panda_link0 is welded to the world by the Python code.

  Reference numbers (pydrake 1.51.1, checked in tests/test_model_files.py):
  total mass 17.99 kg; Drake's gravity generalized force tau_g(0)
  (CalcGravityGeneralizedForces; the holding torque is -tau_g)
  = [0, 3.48, 0, 3.45, 0, -1.30, 0] N*m.
-->
<robot xmlns:drake="http://drake.mit.edu" name="panda">
  <material name="panda_white">
    <color rgba="0.9 0.9 0.9 1.0"/>
  </material>
  <link name="panda_link0">
    <inertial>
      <mass value="2.92"/>
      <origin xyz="-0.025566 -2.88e-05 0.057332" rpy="0 0 0"/>
      <inertia ixx="0.00782229414331" ixy="-1.56191622996e-05" ixz="-0.00126005738123" iyy="0.0109027971813" iyz="1.08233858202e-05" izz="0.0102355503949"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.02 0.0 0.04"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.01 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.01 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.06 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.06 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.03 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.03 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.06 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.09 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.09 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.09 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.12 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.113"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.083"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.02 0.0 0.04"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.01 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.01 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.06 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.06 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.03 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.03 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.06 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.09 -0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.09 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.09 0.05 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.12 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.113"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.083"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <link name="panda_link1">
    <inertial>
      <mass value="2.74"/>
      <origin xyz="0 -0.0324958 -0.0675818" rpy="0 0 0"/>
      <inertia ixx="0.0180416958283" ixy="0.0" ixz="0.0" iyy="0.0159136071891" iyz="0.0046758424612" izz="0.00620690827127"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.13"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.16"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.19"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 -0.04 -0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 -0.0750 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 -0.0350 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.13"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.16"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.19"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 -0.04 -0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 -0.0750 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 -0.0350 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 0.333"/>
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.1750" drake:acceleration="15.0"/>
  </joint>
  <link name="panda_link2">
    <inertial>
      <mass value="2.74"/>
      <origin xyz="0 -0.06861 0.0322285" rpy="0 0 0"/>
      <inertia ixx="0.0182856182281" ixy="0.0" ixz="0.0" iyy="0.00621358421175" iyz="-0.00472844221905" izz="0.0161514346309"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.035"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.075"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 -0.1710 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 -0.1360 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 -0.070 0.040"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.035"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.075"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 -0.1710 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 -0.1360 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 -0.070 0.040"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint2" type="revolute">
    <origin rpy="-1.57079632679 0 0" xyz="0 0 0"/>
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-1.7628" upper="1.7628" velocity="2.1750" drake:acceleration="7.5"/>
  </joint>
  <link name="panda_link3">
    <inertial>
      <mass value="2.38"/>
      <origin xyz="0.0469893 0.0316374 -0.031704" rpy="0 0 0"/>
      <inertia ixx="0.00771376630908" ixy="-0.00248490625138" ixz="-0.00332147581033" iyy="0.00989108008727" iyz="-0.00217796151484" izz="0.00811723558464"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.11"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.07"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0825 0.03 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0825 0.06 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.04 0.03 -0.03"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.11"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.07"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0825 0.03 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0825 0.06 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.04 0.03 -0.03"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint3" type="revolute">
    <origin rpy="1.57079632679 0 0" xyz="0 -0.316 0"/>
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.1750" drake:acceleration="10.0"/>
  </joint>
  <link name="panda_link4">
    <inertial>
      <mass value="2.38"/>
      <origin xyz="-0.0360446 0.0336853 0.031882" rpy="0 0 0"/>
      <inertia ixx="0.00799663881132" ixy="0.00347095570217" ixz="-0.00241222942995" iyy="0.00825390705278" iyz="0.00235774044121" izz="0.0102515004345"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.03"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.0350 0.03 0.04"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.05 0.04 0.01"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.0825 0.0640 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="-0.0825 0.1040 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.03"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.0350 0.03 0.04"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.05 0.04 0.01"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.0825 0.0640 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.0825 0.1040 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint4" type="revolute">
    <origin rpy="1.57079632679 0 0" xyz="0.0825 0 0"/>
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-3.0718" upper="-0.0698" velocity="2.1750" drake:acceleration="12.5"/>
  </joint>
  <link name="panda_link5">
    <inertial>
      <mass value="2.74"/>
      <origin xyz="0 0.0610427 -0.104176" rpy="0 0 0"/>
      <inertia ixx="0.030371374513" ixy="6.50283587108e-07" ixz="-1.05129179916e-05" iyy="0.0288752887402" iyz="-0.00775653445787" izz="0.00444134056164"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.24"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.21"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.09 -0.055"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0850 -0.08"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0850 -0.11"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.13"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.15"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.07 -0.16"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.02"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.0"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.05 -0.20"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.07 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.24"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.21"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.09 -0.055"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0850 -0.08"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0850 -0.11"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.13"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.15"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.07 -0.16"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.02"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.08 -0.0"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.05 -0.20"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.07 -0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint5" type="revolute">
    <origin rpy="-1.57079632679 0 0" xyz="-0.0825 0.384 0"/>
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-2.8973" upper="2.8973" velocity="2.610" drake:acceleration="15.0"/>
  </joint>
  <link name="panda_link6">
    <inertial>
      <mass value="1.55"/>
      <origin xyz="0.0510509 0.009108 0.0106343" rpy="0 0 0"/>
      <inertia ixx="0.00303336450376" ixy="-0.000437276865508" ixz="0.000629257294877" iyy="0.00404479911567" iyz="0.000130472021025" izz="0.00558234286039"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0.08 0.03 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.04 0.01 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.04 0.0 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.01"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.03"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.08 0.03 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.04 0.01 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.04 0.0 0.0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.01"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.03"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint6" type="revolute">
    <origin rpy="1.57079632679 0 0" xyz="0 0 0"/>
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-0.0175" upper="3.7525" velocity="2.610" drake:acceleration="20.0"/>
  </joint>
  <link name="panda_link7">
    <inertial>
      <mass value="0.54"/>
      <origin xyz="0.0109695 0.0107965 0.0650411" rpy="0 0 0"/>
      <inertia ixx="0.000888868887021" ixy="-0.00012239074652" ixz="3.98699829666e-05" iyy="0.000888001373233" iyz="-9.33825115206e-05" izz="0.0007176834609"/>
    </inertial>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.06"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint7" type="revolute">
    <origin rpy="1.57079632679 0 0" xyz="0.088 0 0"/>
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-2.8973" upper="2.8973" velocity="2.610" drake:acceleration="20.0"/>
  </joint>
  <link name="panda_link8">
    <collision>
      <origin rpy="0 0 0" xyz="0.042 0.042 -0.02"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
    </collision>
    <visual>
      <origin rpy="0 0 0" xyz="0.042 0.042 -0.02"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <material name="panda_white"/>
    </visual>
  </link>
  <joint name="panda_joint8" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0.107"/>
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
  </joint>
  <transmission name="panda_tran1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint1">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor1">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000605721456" />
    </actuator>
  </transmission>
  <transmission name="panda_tran2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint2">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor2">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000605721456" />
    </actuator>
  </transmission>
  <transmission name="panda_tran3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint3">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor3">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000462474144" />
    </actuator>
  </transmission>
  <transmission name="panda_tran4">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint4">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor4">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000462474144" />
    </actuator>
  </transmission>
  <transmission name="panda_tran5">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint5">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor5">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000205544064" />
    </actuator>
  </transmission>
  <transmission name="panda_tran6">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint6">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor6">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000205544064" />
    </actuator>
  </transmission>
  <transmission name="panda_tran7">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint7">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor7">
      <hardwareInterface>PositionJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
      <drake:gear_ratio value="100.0" />
      <drake:rotor_inertia value="0.0000205544064" />
    </actuator>
  </transmission>
  <drake:collision_filter_group name="group_link57">
    <drake:member link="panda_link5"/>
    <drake:member link="panda_link7"/>
    <drake:ignored_collision_filter_group name="group_link57"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="group_link68">
    <drake:member link="panda_link6"/>
    <drake:member link="panda_link8"/>
    <drake:ignored_collision_filter_group name="group_link68"/>
  </drake:collision_filter_group>
</robot>
