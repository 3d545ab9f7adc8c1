<?xml version="1.0"?>
<!-- A small table-top cabinet with one drawer, for sari's "open the drawer" skill.
     Frame: origin at the centre of the cabinet's bottom face; the drawer slides
     out along +x (the front). Outer size 0.30 (x) x 0.34 (y) x 0.20 (z) m. -->
<robot name="drawer_cabinet">
  <material name="wood"><color rgba="0.62 0.45 0.30 1"/></material>
  <material name="front"><color rgba="0.80 0.66 0.48 1"/></material>
  <material name="metal"><color rgba="0.25 0.25 0.28 1"/></material>

  <link name="cabinet">
    <inertial><origin xyz="0 0 0.10"/><mass value="8.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <!-- bottom, top, left, right, back panels -->
    <visual><origin xyz="0 0 0.01"/><geometry><box size="0.30 0.34 0.02"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0 0 0.01"/><geometry><box size="0.30 0.34 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.19"/><geometry><box size="0.30 0.34 0.02"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0 0 0.19"/><geometry><box size="0.30 0.34 0.02"/></geometry></collision>
    <visual><origin xyz="0 0.16 0.10"/><geometry><box size="0.30 0.02 0.16"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0 0.16 0.10"/><geometry><box size="0.30 0.02 0.16"/></geometry></collision>
    <visual><origin xyz="0 -0.16 0.10"/><geometry><box size="0.30 0.02 0.16"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0 -0.16 0.10"/><geometry><box size="0.30 0.02 0.16"/></geometry></collision>
    <visual><origin xyz="-0.14 0 0.10"/><geometry><box size="0.02 0.30 0.16"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="-0.14 0 0.10"/><geometry><box size="0.02 0.30 0.16"/></geometry></collision>
  </link>

  <!-- The drawer box: front panel, bottom, sides, back. Closed at q = 0. -->
  <link name="drawer">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <visual><origin xyz="0.14 0 0"/><geometry><box size="0.02 0.30 0.15"/></geometry><material name="front"/></visual>
    <collision><origin xyz="0.14 0 0"/><geometry><box size="0.02 0.30 0.15"/></geometry></collision>
    <visual><origin xyz="0.005 0 -0.065"/><geometry><box size="0.25 0.27 0.01"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0.005 0 -0.065"/><geometry><box size="0.25 0.27 0.01"/></geometry></collision>
    <visual><origin xyz="0.005 0.13 -0.025"/><geometry><box size="0.25 0.01 0.07"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0.005 0.13 -0.025"/><geometry><box size="0.25 0.01 0.07"/></geometry></collision>
    <visual><origin xyz="0.005 -0.13 -0.025"/><geometry><box size="0.25 0.01 0.07"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0.005 -0.13 -0.025"/><geometry><box size="0.25 0.01 0.07"/></geometry></collision>
    <visual><origin xyz="-0.115 0 -0.025"/><geometry><box size="0.01 0.27 0.07"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="-0.115 0 -0.025"/><geometry><box size="0.01 0.27 0.07"/></geometry></collision>
  </link>
  <joint name="drawer_slide" type="prismatic">
    <parent link="cabinet"/><child link="drawer"/>
    <origin xyz="0.0 0 0.10"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.22" effort="200" velocity="1.0"/>
    <dynamics damping="2.0" friction="0.5"/>
  </joint>

  <!-- Bar handle 4 cm in front of the drawer front, at the drawer's mid-height. -->
  <link name="handle">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.016 0.12 0.016"/></geometry><material name="metal"/></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.016 0.12 0.016"/></geometry></collision>
    <visual><origin xyz="-0.02 0.05 0"/><geometry><box size="0.03 0.012 0.012"/></geometry><material name="metal"/></visual>
    <visual><origin xyz="-0.02 -0.05 0"/><geometry><box size="0.03 0.012 0.012"/></geometry><material name="metal"/></visual>
  </link>
  <joint name="handle_mount" type="fixed">
    <parent link="drawer"/><child link="handle"/>
    <origin xyz="0.19 0 0"/>
  </joint>
</robot>
