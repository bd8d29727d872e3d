<?xml version="1.0"?>
<!-- The planar two-link pendulum of tests/support/planar_pendulum.hpp (PlanarParams defaults).
     The base joint's rpy turns the base z (gravity) into the pendulum's −y, so the links swing
     in their x–y plane with gravity (0, −g, 0) in that plane. Body inertias about the centre of
     mass: (0.1 I, I, I), I = 0.053 and 0.02. "tip" is a fixed, massless frame at link 2's end. -->
<robot name="two_link_pendulum">
  <link name="world"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.35 0 0" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0053" ixy="0" ixz="0" iyy="0.053" iyz="0" izz="0.053"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="shoulder" type="continuous">
    <parent link="world"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.7 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
    <dynamics damping="0.25"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
</robot>
