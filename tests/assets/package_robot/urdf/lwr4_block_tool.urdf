<?xml version="1.0"?>
<!-- A test robot: hrisim's LWR4 (assets/lwr4/lwr4.urdf: the same joints, inertias, drives and
     limits; its link meshes by a relative path) whose tool is a block of 0.04 x 0.04 x 0.12 m,
     drawn and collided as the mesh package://hrisim_test_robot/meshes/tool_block.obj (found in
     ../meshes, a parent folder of this file's). -->
<robot name="lwr4">
  <material name="kuka_orange"><color rgba="1.0 0.45 0.0 1.0"/></material>
  <material name="kuka_grey"><color rgba="0.55 0.55 0.58 1.0"/></material>
  <material name="tool_blue"><color rgba="0.15 0.35 0.85 1.0"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="-0.00064 0.00001 0.04823" rpy="0 0 0"/>
      <mass value="1.2103"/>
      <inertia ixx="2.626e-3" iyy="2.807e-3" izz="3.070e-3" ixy="-5.3e-7" ixz="3.78e-5" iyz="-2.6e-7"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/base_link.obj"/></geometry><material name="kuka_grey"/></visual>
    <collision>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <geometry><cylinder radius="0.081" length="0.102"/></geometry>
    </collision>
  </link>

  <!-- A1 -->
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.9198621771937625" effort="176"/>
    <drive reflected_inertia="2.01" gear_ratio="160" coulomb_friction="11.9" viscous_friction="14.4"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0.02333 0.11815" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="1.561e-2" iyy="1.535e-2" izz="4.407e-3" ixy="6e-8" ixz="-1.6e-7" iyz="3.192e-3"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_1.obj"/></geometry><material name="kuka_orange"/></visual>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.02 0.2085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>

  <!-- A2 -->
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.2085" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.9198621771937625" effort="176"/>
    <drive reflected_inertia="2.01" gear_ratio="160" coulomb_friction="11.5" viscous_friction="15.3"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 -0.03275 0.07366" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="1.423e-2" iyy="1.413e-2" izz="4.248e-3" ixy="-4e-8" ixz="1.7e-7" iyz="2.281e-3"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_2.obj"/></geometry><material name="kuka_orange"/></visual>
    <collision>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>

  <!-- E1 (the redundant upper-arm roll) -->
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.1915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.234021442552742" effort="100"/>
    <drive reflected_inertia="2.01" gear_ratio="160" coulomb_friction="8.98" viscous_friction="6.55"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 -0.02333 0.11815" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="1.561e-2" iyy="1.535e-2" izz="4.407e-3" ixy="5e-8" ixz="1.2e-7" iyz="-3.192e-3"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_3.obj"/></geometry><material name="kuka_orange"/></visual>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.02 0.2085" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>

  <!-- A3 (the elbow) -->
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.2085" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.234021442552742" effort="100"/>
    <drive reflected_inertia="1.92" gear_ratio="160" coulomb_friction="8.35" viscous_friction="11"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0.03275 0.07366" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="1.423e-2" iyy="1.413e-2" izz="4.248e-3" ixy="-6e-8" ixz="-1.6e-7" iyz="-2.281e-3"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_4.obj"/></geometry><material name="kuka_orange"/></visual>
    <collision>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>

  <!-- A4 -->
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0.1915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="3.560471674068432" effort="100"/>
    <drive reflected_inertia="0.776" gear_ratio="160" coulomb_friction="8.31" viscous_friction="4.29"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0.02080 0.08617" rpy="0 0 0"/>
      <mass value="1.6006"/>
      <inertia ixx="8.808e-3" iyy="8.135e-3" izz="3.597e-3" ixy="1.2e-7" ixz="-5.7e-8" iyz="2.614e-3"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_5.obj"/></geometry><material name="kuka_orange"/></visual>
    <collision>
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>

  <!-- A5 (wrist) -->
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0.1985" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="3.211405823669566" effort="38"/>
    <drive reflected_inertia="0.391" gear_ratio="160" coulomb_friction="4.72" viscous_friction="2.26"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 -0.00447 -0.00299" rpy="0 0 0"/>
      <mass value="1.4930"/>
      <inertia ixx="2.985e-3" iyy="2.998e-3" izz="3.236e-3" ixy="0" ixz="0" iyz="-2.54e-5"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_6.obj"/></geometry><material name="kuka_grey"/></visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>

  <!-- A6 (flange roll); link_7's frame lies on the flange face -->
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/><child link="link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="3.211405823669566" effort="38"/>
    <drive reflected_inertia="0.399" gear_ratio="160" coulomb_friction="6.04" viscous_friction="1.6"/>
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 -0.01579" rpy="0 0 0"/>
      <mass value="0.1087"/>
      <inertia ixx="4.179e-5" iyy="4.179e-5" izz="7.008e-5" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><mesh filename="../../../../assets/lwr4/meshes/link_7.obj"/></geometry><material name="kuka_grey"/></visual>
    <collision>
      <origin xyz="0 0 -0.0155" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.031"/></geometry>
    </collision>
  </link>

  <!-- The tool: a solid stick of 0.12 m and radius 0.015 m, 0.2 kg, fixed to the flange.
       Inertia about its centre: ixx = iyy = m (3 r^2 + l^2) / 12, izz = m r^2 / 2. -->
  <joint name="tool_joint" type="fixed">
    <parent link="link_7"/><child link="tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="2.5125e-4" iyy="2.5125e-4" izz="2.25e-5" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><mesh filename="package://hrisim_test_robot/meshes/tool_block.obj"/></geometry><material name="tool_blue"/></visual>
    <collision>
      <geometry><mesh filename="package://hrisim_test_robot/meshes/tool_block.obj"/></geometry>
    </collision>
  </link>

  <!-- The task's end-effector frame: the tip of the tool. -->
  <joint name="tool_tip_joint" type="fixed">
    <parent link="tool"/><child link="tool_tip"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="tool_tip"/>
</robot>
