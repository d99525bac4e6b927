<?xml version="1.0"?>
<!-- latnav example: a Husky-class four-wheel skid-steer rover, written for latnav.
     Chassis 0.99 x 0.54 m, wheels radius 0.165 m, 0.11 m wide, wheelbase 0.51 m, track 0.56 m:
     overall 0.99 x 0.67 m. Base frame: base_link, on the ground between the axles. -->
<robot name="skid_steer_rover">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><box size="0.99 0.54 0.2"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.05 0 0.34" rpy="0 0 0"/>
      <geometry><box size="0.6 0.4 0.08"/></geometry>
    </collision>
  </link>
  <link name="front_left_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.11"/></geometry>
    </collision>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_left_wheel_link"/>
    <origin xyz="0.255 0.28 0.165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="front_right_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.11"/></geometry>
    </collision>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_right_wheel_link"/>
    <origin xyz="0.255 -0.28 0.165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="rear_left_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.11"/></geometry>
    </collision>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rear_left_wheel_link"/>
    <origin xyz="-0.255 0.28 0.165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="rear_right_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.165" length="0.11"/></geometry>
    </collision>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rear_right_wheel_link"/>
    <origin xyz="-0.255 -0.28 0.165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="lidar_mount">
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="lidar_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_mount"/>
    <origin xyz="0.3 0 0.38" rpy="0 0 0"/>
  </joint>
  <link name="front_camera_optical"/>
  <joint name="front_camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_camera_optical"/>
    <origin xyz="0.42 0 0.55" rpy="0 0.45 0"/>
  </joint>
</robot>
