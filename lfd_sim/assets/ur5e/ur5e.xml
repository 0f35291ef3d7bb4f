<mujoco model="ur5e">
  <!-- UR5e built by lfd-sim from the published UR e-Series DH parameters; see README.md. -->
  <compiler angle="radian" autolimits="true"/>
  <option integrator="implicitfast"/>
  <default>
    <default class="ur5e">
      <joint axis="0 0 1" damping="2"/>
      <geom contype="1" conaffinity="1" group="2" density="0"/>
    </default>
  </default>
  <worldbody>
    <body name="base" childclass="ur5e">
      <geom name="base_geom" type="cylinder" size="0.075 0.04" pos="0 0 0.04" rgba="0.3 0.3 0.35 1"/>
      <body name="shoulder_link" pos="0 0 0" quat="1 0 0 0">
        <inertial pos="0 0 0.08125" mass="3.761" fullinertia="0.0135651 0.0135651 0.0105778 0 0 0"/>
        <joint name="shoulder_pan_joint" range="-6.283185307 6.283185307" actuatorfrcrange="-150 150" armature="0.1"/>
        <geom name="shoulder_joint_geom" type="cylinder" size="0.075 0.075" rgba="0.55 0.6 0.7 1"/>
        <geom name="shoulder_link_geom" type="capsule" size="0.06" fromto="0 0 0 0 0 0.1625" rgba="0.75 0.78 0.82 1"/>
        <body name="upper_arm_link" pos="0 0 0.1625" quat="0.707106781187 0.707106781187 0 0">
          <inertial pos="-0.2125 0 0" mass="8.058" fullinertia="0.0145044 0.128542 0.128542 0 0 0"/>
          <joint name="shoulder_lift_joint" range="-6.283185307 6.283185307" actuatorfrcrange="-150 150" armature="0.1"/>
          <geom name="upper_arm_joint_geom" type="cylinder" size="0.06 0.06" rgba="0.55 0.6 0.7 1"/>
          <geom name="upper_arm_link_geom" type="capsule" size="0.048" fromto="0 0 0 -0.425 0 0" rgba="0.75 0.78 0.82 1"/>
          <body name="forearm_link" pos="-0.425 0 0" quat="1 0 0 0">
            <inertial pos="-0.1961 0 0" mass="2.846" fullinertia="0.00288157 0.037922 0.037922 0 0 0"/>
            <joint name="elbow_joint" range="-3.141592654 3.141592654" actuatorfrcrange="-150 150" armature="0.1"/>
            <geom name="forearm_joint_geom" type="cylinder" size="0.045 0.045" rgba="0.55 0.6 0.7 1"/>
            <geom name="forearm_link_geom" type="capsule" size="0.036" fromto="0 0 0 -0.3922 0 0" rgba="0.75 0.78 0.82 1"/>
            <body name="wrist_1_link" pos="-0.3922 0 0" quat="1 0 0 0">
              <inertial pos="0 0 0.06665" mass="1.37" fullinertia="0.00257661 0.00257661 0.001096 0 0 0"/>
              <joint name="wrist_1_joint" range="-6.283185307 6.283185307" actuatorfrcrange="-28 28" armature="0.02"/>
              <geom name="wrist_1_joint_geom" type="cylinder" size="0.04 0.04" rgba="0.55 0.6 0.7 1"/>
              <geom name="wrist_1_link_geom" type="capsule" size="0.032" fromto="0 0 0 0 0 0.1333" rgba="0.75 0.78 0.82 1"/>
              <body name="wrist_2_link" pos="0 0 0.1333" quat="0.707106781187 0.707106781187 0 0">
                <inertial pos="0 0 0.04985" mass="1.3" fullinertia="0.00159684 0.00159684 0.00104 0 0 0"/>
                <joint name="wrist_2_joint" range="-6.283185307 6.283185307" actuatorfrcrange="-28 28" armature="0.02"/>
                <geom name="wrist_2_joint_geom" type="cylinder" size="0.04 0.04" rgba="0.55 0.6 0.7 1"/>
                <geom name="wrist_2_link_geom" type="capsule" size="0.032" fromto="0 0 0 0 0 0.0997" rgba="0.75 0.78 0.82 1"/>
                <body name="wrist_3_link" pos="0 0 0.0997" quat="0.707106781187 -0.707106781187 0 0">
                  <inertial pos="0 0 0.0498" mass="0.365" fullinertia="0.000413519 0.000413519 0.000223563 0 0 0"/>
                  <joint name="wrist_3_joint" range="-6.283185307 6.283185307" actuatorfrcrange="-28 28" armature="0.02"/>
                  <geom name="wrist_3_joint_geom" type="cylinder" size="0.035 0.035" rgba="0.55 0.6 0.7 1"/>
                  <geom name="wrist_3_link_geom" type="capsule" size="0.028" fromto="0 0 0 0 0 0.0996" rgba="0.75 0.78 0.82 1"/>
                  <site name="attachment_site" pos="0 0 0.0996" size="0.005" rgba="1 0 0 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="shoulder_pan_joint_pos" joint="shoulder_pan_joint" kp="2500" ctrlrange="-6.2832 6.2832" forcerange="-150 150"/>
    <position name="shoulder_lift_joint_pos" joint="shoulder_lift_joint" kp="2500" ctrlrange="-6.2832 6.2832" forcerange="-150 150"/>
    <position name="elbow_joint_pos" joint="elbow_joint" kp="1500" ctrlrange="-6.2832 6.2832" forcerange="-150 150"/>
    <position name="wrist_1_joint_pos" joint="wrist_1_joint" kp="400" ctrlrange="-6.2832 6.2832" forcerange="-28 28"/>
    <position name="wrist_2_joint_pos" joint="wrist_2_joint" kp="400" ctrlrange="-6.2832 6.2832" forcerange="-28 28"/>
    <position name="wrist_3_joint_pos" joint="wrist_3_joint" kp="200" ctrlrange="-6.2832 6.2832" forcerange="-28 28"/>
    <velocity name="shoulder_pan_joint_vel" joint="shoulder_pan_joint" kv="250" ctrlrange="-3.1416 3.1416" forcerange="-150 150"/>
    <velocity name="shoulder_lift_joint_vel" joint="shoulder_lift_joint" kv="250" ctrlrange="-3.1416 3.1416" forcerange="-150 150"/>
    <velocity name="elbow_joint_vel" joint="elbow_joint" kv="150" ctrlrange="-3.1416 3.1416" forcerange="-150 150"/>
    <velocity name="wrist_1_joint_vel" joint="wrist_1_joint" kv="40" ctrlrange="-3.1416 3.1416" forcerange="-28 28"/>
    <velocity name="wrist_2_joint_vel" joint="wrist_2_joint" kv="40" ctrlrange="-3.1416 3.1416" forcerange="-28 28"/>
    <velocity name="wrist_3_joint_vel" joint="wrist_3_joint" kv="20" ctrlrange="-3.1416 3.1416" forcerange="-28 28"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0 -1.5707963267948966 1.5707963267948966 -1.5707963267948966 -1.5707963267948966 0"
         ctrl="0 -1.5707963267948966 1.5707963267948966 -1.5707963267948966 -1.5707963267948966 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
