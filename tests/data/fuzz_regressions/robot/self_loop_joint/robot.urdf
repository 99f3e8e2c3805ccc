<?xml version="1.0"?>
<!-- Minimised from a fuzz_robot input: joint 'j1' names link 'finger' as its parent and its child.
     urdfdom leaves 'finger' outside the tree (and leaks it: a shared_ptr cycle); bigrasp used to drop
     it silently, so a profile naming it failed with "'finger' which is not in 'robot.urdf'". -->
<robot name="self_loop">
  <link name="base"/>
  <link name="palm"/>
  <link name="finger"/>
  <joint name="j0" type="revolute">
    <parent link="base"/><child link="palm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="finger"/><child link="finger"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
