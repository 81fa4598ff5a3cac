<?xml version="1.0"?>
<!-- qdgrasp's built-in parallel-jaw gripper: primitives only, Panda-like dimensions
     (palm 63 x 204 x 58 mm, fingers 20 x 15 x 54 mm starting 58.4 mm above the base, opening
     0 to 2 x 40 mm). Written for qdgrasp; not derived from any vendor model. -->
<robot name="builtin_parallel">
  <link name="palm">
    <visual><origin xyz="0 0 0.029"/><geometry><box size="0.063 0.204 0.058"/></geometry></visual>
    <collision><origin xyz="0 0 0.029"/><geometry><box size="0.063 0.204 0.058"/></geometry></collision>
    <inertial><origin xyz="0 0 0.029"/><mass value="0.68"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0026"/></inertial>
  </link>
  <link name="left_finger">
    <visual><origin xyz="0 0.0075 0.027"/><geometry><box size="0.02 0.015 0.054"/></geometry></visual>
    <collision><origin xyz="0 0.0075 0.027"/><geometry><box size="0.02 0.015 0.054"/></geometry></collision>
    <inertial><origin xyz="0 0.0075 0.027"/><mass value="0.01"/>
      <inertia ixx="2.6e-6" ixy="0" ixz="0" iyy="2.8e-6" iyz="0" izz="0.5e-6"/></inertial>
  </link>
  <link name="right_finger">
    <visual><origin xyz="0 -0.0075 0.027"/><geometry><box size="0.02 0.015 0.054"/></geometry></visual>
    <collision><origin xyz="0 -0.0075 0.027"/><geometry><box size="0.02 0.015 0.054"/></geometry></collision>
    <inertial><origin xyz="0 -0.0075 0.027"/><mass value="0.01"/>
      <inertia ixx="2.6e-6" ixy="0" ixz="0" iyy="2.8e-6" iyz="0" izz="0.5e-6"/></inertial>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="palm"/><child link="left_finger"/>
    <origin xyz="0 0 0.0584"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="100"/>
  </joint>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="palm"/><child link="right_finger"/>
    <origin xyz="0 0 0.0584"/><axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="100"/>
    <mimic joint="left_finger_joint"/>
  </joint>
</robot>
