<?xml version="1.0"?>
<!--
  The PR2's torso lift and right arm, written by this project from the published
  kinematic figures (joint origins, axes, limits and safety-controller values of the
  PR2 description, pr2_common `shoulder_v0`, `upper_arm_v0`, `forearm_v0`,
  `gripper_v0`, `torso_v0`, with VELOCITY_LIMIT_SCALE = 0.6). Kinematics only: no
  meshes, no inertias. The kinematics crate's tests check it joint by joint and by FK
  against the full reference robot.
  Units: m, rad, m/s, rad/s, N, N m. Every origin has rpy = 0.
-->
<robot name="pr2_right_arm">
  <link name="base_link"/>
  <link name="torso_lift_link"/>
  <link name="r_shoulder_pan_link"/>
  <link name="r_shoulder_lift_link"/>
  <link name="r_upper_arm_roll_link"/>
  <link name="r_upper_arm_link">
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.07" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="r_elbow_flex_link"/>
  <link name="r_forearm_roll_link"/>
  <link name="r_forearm_link">
    <collision>
      <origin xyz="0.1605 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.055" length="0.321"/></geometry>
    </collision>
  </link>
  <link name="r_wrist_flex_link"/>
  <link name="r_wrist_roll_link"/>
  <link name="r_gripper_palm_link">
    <collision>
      <origin xyz="0.045 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>
  <link name="r_gripper_tool_frame"/>

  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.33" velocity="0.013" effort="10000"/>
    <safety_controller soft_lower_limit="0.0115" soft_upper_limit="0.325" k_position="100" k_velocity="2000000"/>
  </joint>

  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="r_shoulder_pan_link"/>
    <origin xyz="0 -0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2853981634" upper="0.714601836603" velocity="2.088" effort="30"/>
    <safety_controller soft_lower_limit="-2.1353981634" soft_upper_limit="0.564601836603" k_position="100" k_velocity="10"/>
  </joint>

  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/>
    <child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" velocity="2.082" effort="30"/>
    <safety_controller soft_lower_limit="-0.3536" soft_upper_limit="1.2963" k_position="100" k_velocity="10"/>
  </joint>

  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/>
    <child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9" upper="0.8" velocity="3.27" effort="30"/>
    <safety_controller soft_lower_limit="-3.75" soft_upper_limit="0.65" k_position="100" k_velocity="2"/>
  </joint>

  <joint name="r_upper_arm_joint" type="fixed">
    <parent link="r_upper_arm_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.0" velocity="3.3" effort="30"/>
    <safety_controller soft_lower_limit="-2.1213" soft_upper_limit="-0.15" k_position="100" k_velocity="3"/>
  </joint>

  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/>
    <child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit velocity="3.6" effort="30"/>
    <safety_controller k_velocity="1"/>
  </joint>

  <joint name="r_forearm_joint" type="fixed">
    <parent link="r_forearm_roll_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0.0" velocity="3.078" effort="10"/>
    <safety_controller soft_lower_limit="-2.0" soft_upper_limit="-0.1" k_position="20" k_velocity="4"/>
  </joint>

  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/>
    <child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit velocity="3.6" effort="10"/>
    <safety_controller k_velocity="2"/>
  </joint>

  <joint name="r_gripper_palm_joint" type="fixed">
    <parent link="r_wrist_roll_link"/>
    <child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
</robot>
