<?xml version="1.0"?>
<!-- The meshes of handarm's tests as a ROS package: package://handarm_test_meshes/... resolves to this folder. -->
<package format="3">
  <name>handarm_test_meshes</name>
  <version>0.1.0</version>
  <description>Collision and visual mesh fixtures of handarm's tests</description>
  <maintainer email="handarm@example.org">handarm</maintainer>
  <license>BSD-3-Clause</license>
</package>
