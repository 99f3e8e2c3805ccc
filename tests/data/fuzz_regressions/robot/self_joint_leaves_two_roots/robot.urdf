<?xml version="1.0"?>
<robot name="test_underactuated">
  <link name="base_link">
    <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.4 0.4 0.1"/></geometry></collision>
  </link>
  <joint name="torso_joint" type="fixed">
    <parent link="base_link"/>
    <child link="chest"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
  </joint>
  <link name="chest">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.3 0.3"/></geometry></collision>
  </link>
  <joint name="left_shoulder_yaw" type="revolute">
    <parent link="chest"/>
    <child link="left_shoulder_link"/>
    <origin xyz="0 0.250 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <link name="left_shoulder_link">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <joint name="left_shoulder_pitch" type="revolute">
    <parent link="left_shoulder_link"/>
    <child link="left_upper_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="left_upper_link">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.04" length="0.22"/></geometry></collision>
  </link>
  <joint name="left_shoulder_roll" type="revolute">
    <parent link="left_upper_link"/>
    <child link="left_upper_roll_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <link name="left_upper_roll_link">
  </link>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper_roll_link"/>
    <child link="left_fore_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <link name="left_fore_link">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.035" length="0.22"/></geometry></collision>
  </link>
  <joint name="left_wrist_pitch" type="revolute">
    <parent link="left_fore_link"/>
    <child link="left_wrist_pitch_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="left_wrist_pitch_link">
  </link>
  <joint name="left_wrist_roll" type="revolute">
    <parent link="left_wrist_pitch_link"/>
    <child link="left_wrist"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <link name="left_wrist">
    <collision><origin xyz="0.02 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.03" length="0.04"/></geometry></collision>
  </link>
  <joint name="left_palm_mount" type="fixed">
    <parent link="left_wrist"/>
    <child link="left_palm"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963 0"/>
  </joint>
  <link name="left_palm">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.1 0.1 0.02"/></geometry></collision>
  </link>
  <joint name="left_fa_j0" type="revolute">
    <parent link="left_palm"/>
    <child link="left_fa_0"/>
    <origin xyz="0.0450 0.0250 0.0100" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
  </joint>
  <link name="left_fa_0">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_fa_j1" type="revolute">
    <parent link="left_fa_0"/>
    <child link="left_fa_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="0.9" offset="0"/>
  </joint>
  <link name="left_fa_1">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_fa_j2" type="revolute">
    <parent link="left_fa_1"/>
    <child link="left_fa_2"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="0.8" offset="0"/>
  </joint>
  <link name="left_fa_2">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_fb_j0" type="revolute">
    <parent link="left_palm"/>
    <child link="left_fb_0"/>
    <origin xyz="0.0450 -0.0250 0.0100" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="1" offset="0"/>
  </joint>
  <link name="left_fb_0">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_fb_j1" type="revolute">
    <parent link="left_fb_0"/>
    <child link="left_fb_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="0.9" offset="0"/>
  </joint>
  <link name="left_fb_1">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_fb_j2" type="revolute">
    <parent link="left_fb_1"/>
    <child link="left_fb_2"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="0.8" offset="0"/>
  </joint>
  <link name="left_fb_2">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_th_j0" type="revolute">
    <parent link="left_palm"/>
    <child link="left_th_0"/>
    <origin xyz="-0.0450 0.0000 0.0100" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="1" offset="0"/>
  </joint>
  <link name="left_th_0">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_th_j1" type="revolute">
    <parent link="left_th_0"/>
    <child link="left_th_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="0.9" offset="0"/>
  </joint>
  <link name="left_th_1">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="left_th_j2" type="revolute">
    <parent link="left_th_1"/>
    <child link="left_th_2"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="left_fa_j0" multiplier="0.8" offset="0"/>
  </joint>
  <link name="left_th_2">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_shoulder_yaw" type="revolute">
    <parent link="chest"/>
    <child link="right_shoulder_link"/>
    <origin xyz="0 -0.250 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <link name="right_shoulder_link">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <joint name="right_shoulder_pitch" type="revolute">
    <parent link="right_shoulder_link"/>
    <child link="right_upper_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="right_upper_link">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.04" length="0.22"/></geometry></collision>
  </link>
  <joint name="right_shoulder_roll" type="revolute">
    <parent link="right_upper_link"/>
    <child link="right_upper_roll_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <link name="right_upper_roll_link">
  </link>
  <joint name="right_elbow" type="revolute">
    <parent link="right_upper_roll_link"/>
    <child link="right_fore_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <link name="right_fore_link">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.035" length="0.22"/></geometry></collision>
  </link>
  <joint name="right_wrist_pitch" type="revolute">
    <parent link="right_fore_link"/>
    <child link="right_wrist_pitch_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="right_wrist_pitch_link">
  </link>
  <joint name="right_wrist_roll" type="revolute">
    <parent link="right_wrist_pitch_link"/>
    <child link="right_wrist"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <link name="right_wrist">
    <collision><origin xyz="0.02 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.03" length="0.04"/></geometry></collision>
  </link>
  <joint name="right_palm_mount" type="fixed">
    <parent link="right_wrist"/>
    <child link="right_palm"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963 0"/>
  </joint>
  <link name="right_palm">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.1 0.1 0.02"/></geometry></collision>
  </link>
  <joint name="right_fa_j0" type="revolute">
    <parent link="right_palm"/>
    <child link="right_fa_0"/>
    <origin xyz="0.0450 0.0250 0.0100" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
  </joint>
  <link name="right_fa_0">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_fa_j1" type="revolute">
    <parent link="right_fa_0"/>
    <child link="right_fa_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="0.9" offset="0"/>
  </joint>
  <link name="right_fa_1">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_fa_j2" type="revolute">
    <parent link="right_fa_1"/>
    <child link="right_fa_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="0.8" offset="0"/>
  </joint>
  <link name="right_fa_2">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_fb_j0" type="revolute">
    <parent link="right_palm"/>
    <child link="right_fb_0"/>
    <origin xyz="0.0450 -0.0250 0.0100" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="1" offset="0"/>
  </joint>
  <link name="right_fb_0">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_fb_j1" type="revolute">
    <parent link="right_fb_0"/>
    <child link="right_fb_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="0.9" offset="0"/>
  </joint>
  <link name="right_fb_1">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_fb_j2" type="revolute">
    <parent link="right_fb_1"/>
    <child link="right_fb_2"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="0.8" offset="0"/>
  </joint>
  <link name="right_fb_2">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_th_j0" type="revolute">
    <parent link="right_palm"/>
    <child link="right_th_0"/>
    <origin xyz="-0.0450 0.0000 0.0100" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="1" offset="0"/>
  </joint>
  <link name="right_th_0">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_th_j1" type="revolute">
    <parent link="right_th_0"/>
    <child link="right_th_1"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="0.9" offset="0"/>
  </joint>
  <link name="right_th_1">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
  <joint name="right_th_j2" type="revolute">
    <parent link="right_th_1"/>
    <child link="right_th_2"/>
    <origin xyz="0 0 0.0350" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.7" effort="10" velocity="1"/>
    <mimic joint="right_fa_j0" multiplier="0.8" offset="0"/>
  </joint>
  <link name="right_th_2">
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><box size="0.012 0.012 0.0336"/></geometry></collision>
  </link>
</robot>
