<?xml version="1.0"?>
<!-- A fingertip on a horizontal slide (tests/test_plant_meshes.cpp): its only collision shape is a 2 cm cube
     mesh, found through its package; its visual is the same cube as an OBJ, in green. The tip's +x face is at
     x = 0.06 m + q. -->
<robot name="pusher">
  <material name="green"><color rgba="0.1 0.8 0.1 1.0"/></material>
  <link name="base_link">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.05" effort="100" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="carriage"/>
    <child link="tip"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip">
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://handarm_test_meshes/meshes/box.obj"/></geometry>
      <material name="green"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://handarm_test_meshes/meshes/box.stl"/></geometry>
    </collision>
  </link>
</robot>
