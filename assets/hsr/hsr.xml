<mujoco model="hsr">
  <!-- HSR-like mobile manipulator built from primitives. Kinematics (joint names, frames, axes,
       ranges, velocity limits, link masses) follow Toyota's hsrb4s.urdf; see README.md. -->
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="hsr">
      <joint damping="0.5" armature="0.01"/>
      <!-- Robot geoms: contype 2 / conaffinity 1 collide with props (contype 1) but not with
           each other or with the floor (contype 2, conaffinity 1); see README.md. -->
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom contype="2" conaffinity="1" group="1" density="0" friction="0.8 0.01 0.001"/>
        <default class="finger_l">
          <geom type="box" contype="6" conaffinity="1" rgba="0.15 0.15 0.15 1"/>
        </default>
        <default class="finger_r">
          <geom type="box" contype="2" conaffinity="5" rgba="0.15 0.15 0.15 1"/>
        </default>
        <default class="pad">
          <geom type="box" condim="4" friction="1.5 0.02 0.0005" solimp="0.95 0.99 0.001"
                solref="0.004 1" priority="1" rgba="0.85 0.45 0.2 1"/>
        </default>
      </default>
      <!-- The head and torso top: geom group 4, left out of the renders of head_rgbd_sensor
           (which sits in them) and head_fixed (which the head passes once the base drives). -->
      <default class="head">
        <geom contype="2" conaffinity="1" group="4" density="0"/>
      </default>
      <default class="arm">
        <joint damping="2" armature="0.05"/>
      </default>
      <default class="finger">
        <joint damping="0.05" armature="0.001"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="hsr_white" rgba="0.92 0.92 0.94 1"/>
    <material name="hsr_dark" rgba="0.18 0.19 0.22 1"/>
    <material name="hsr_gray" rgba="0.55 0.57 0.6 1"/>
    <material name="hsr_accent" rgba="0.2 0.45 0.8 1"/>
  </asset>

  <worldbody>
    <!-- base_link sits on the floor (z = 0 is the footprint); the omni base is three planar
         joints in the world frame: base_x, base_y (slides) and base_yaw (hinge). -->
    <body name="base_link" childclass="hsr">
      <joint name="base_x" type="slide" axis="1 0 0" damping="50" armature="1"/>
      <joint name="base_y" type="slide" axis="0 1 0" damping="50" armature="1"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1" damping="20" armature="0.5"/>
      <geom name="base_body" class="collision" type="cylinder" size="0.215 0.135" pos="0 0 0.155"
            mass="50" material="hsr_white"/>
      <geom name="base_bumper" class="visual" type="cylinder" size="0.22 0.03" pos="0 0 0.05"
            material="hsr_dark"/>
      <geom name="base_torso_column" class="collision" type="box" size="0.07 0.09 0.2"
            pos="-0.07 0 0.49" mass="1" material="hsr_white"/>
      <geom name="base_l_wheel" class="visual" type="cylinder" size="0.04 0.015"
            pos="-0.11 0.133 0.04" quat="0.7071068 0.7071068 0 0" material="hsr_dark"/>
      <geom name="base_r_wheel" class="visual" type="cylinder" size="0.04 0.015"
            pos="-0.11 -0.133 0.04" quat="0.7071068 0.7071068 0 0" material="hsr_dark"/>

      <body name="torso_lift_link" pos="0 0 0.752">
        <joint name="torso_lift_joint" type="slide" axis="0 0 1" range="0 0.345" damping="20"/>
        <geom name="torso_body" class="head" type="box" size="0.06 0.08 0.06"
              pos="-0.06 0 -0.05" mass="3.42" material="hsr_gray"/>
        <body name="head_pan_link" gravcomp="1">
          <joint name="head_pan_joint" axis="0 0 1" range="-3.84 1.75"/>
          <geom name="head_pan_body" class="head" type="cylinder" size="0.05 0.02"
                pos="0 0 0.02" mass="0.57" material="hsr_dark"/>
          <body name="head_tilt_link" pos="0.02 0 0" gravcomp="1">
            <joint name="head_tilt_joint" axis="0 -1 0" range="-1.57 0.52"/>
            <geom name="head_body" class="head" type="box" size="0.08 0.1 0.06"
                  pos="-0.05 0 0.12" mass="2.12" material="hsr_white"/>
            <geom name="head_display" class="head" type="box" contype="0" conaffinity="0"
                  size="0.005 0.09 0.05"
                  pos="0.032 0 0.11" material="hsr_dark"/>
            <geom name="head_rgbd_housing" class="head" type="box" contype="0" conaffinity="0"
                  size="0.02 0.09 0.015"
                  pos="-0.08 0.0 0.215" material="hsr_dark"/>
            <!-- URDF head_rgbd_sensor_link (optical frame: z forward, y down), turned about
                 its x axis by pi into MuJoCo's camera convention (looks along -z, y up). -->
            <camera name="head_rgbd_sensor" pos="-0.079796 0.022 0.215172" xyaxes="0 -1 0 0 0 1"
                    fovy="50"/>
          </body>
        </body>
      </body>

      <body name="arm_lift_link" pos="0 0 0.34">
        <joint name="arm_lift_joint" class="arm" type="slide" axis="0 0 1" range="0 0.69"
               damping="50"/>
        <geom name="arm_lift_shoulder" class="collision" type="box" size="0.075 0.06 0.05"
              pos="0.08 0.06 0" mass="1.28" material="hsr_white"/>
        <body name="arm_flex_link" pos="0.141 0.078 0" gravcomp="1">
          <joint name="arm_flex_joint" class="arm" axis="0 -1 0" range="-2.62 0"/>
          <geom name="arm_flex_body" class="collision" type="capsule" size="0.045"
                fromto="0 0 0.02 0.005 0 0.3" mass="1.34" material="hsr_white"/>
          <geom name="arm_flex_joint_cover" class="visual" type="cylinder" size="0.05 0.05"
                quat="0.7071068 0.7071068 0 0" material="hsr_dark"/>
          <body name="arm_roll_link" pos="0.005 0 0.345" gravcomp="1">
            <joint name="arm_roll_joint" class="arm" axis="0 0 1" range="-2.09 3.84"/>
            <geom name="arm_roll_body" class="collision" type="cylinder" size="0.04 0.035"
                  pos="0 0 -0.04" mass="0.25" material="hsr_gray"/>
            <body name="wrist_flex_link" gravcomp="1">
              <joint name="wrist_flex_joint" class="arm" axis="0 -1 0" range="-1.92 1.22"/>
              <geom name="wrist_flex_body" class="collision" type="cylinder" size="0.035 0.035"
                    quat="0.7071068 0.7071068 0 0" mass="0.68" material="hsr_dark"/>
              <!-- wrist_ft_sensor_mount_link and wrist_roll_link coincide in the URDF (its two
                   fixed F/T-sensor joints cancel), so they are one body here. -->
              <body name="wrist_roll_link" gravcomp="1">
                <joint name="wrist_roll_joint" class="arm" axis="0 0 1" range="-1.92 3.67"/>
                <geom name="wrist_roll_body" class="collision" type="cylinder" size="0.035 0.045"
                      pos="0 0 0.075" mass="0.77" material="hsr_white"/>
                <body name="hand_palm_link" pos="0.012 0 0.1405" quat="0 0 0 1" gravcomp="1">
                  <geom name="hand_palm_body" class="collision" type="box"
                        size="0.035 0.045 0.015" pos="-0.005 0 -0.012" mass="0.15"
                        material="hsr_gray"/>
                  <geom name="hand_palm_accent" class="visual" size="0.036 0.046 0.003"
                        pos="-0.005 0 -0.028" material="hsr_accent"/>
                  <camera name="hand_camera" pos="0.039 0 -0.0045" xyaxes="1 0 0 0 -1 0"
                          fovy="70"/>
                  <!-- Grasp site: between the finger pads, the target of the ee_pose action;
                       z is the approach axis, the fingers close along y. -->
                  <site name="grasp_site" pos="0 0 0.0775" size="0.006" rgba="1 0 0 0.6"
                        group="4"/>

                  <body name="hand_l_proximal_link" pos="-0.01675 -0.0245 -0.0175" gravcomp="1">
                    <joint name="hand_motor_joint" class="finger" axis="1 0 0"
                           range="-0.798 1.24"/>
                    <geom name="hand_l_proximal_body" class="finger_l" size="0.011 0.005 0.035"
                          pos="0.01675 -0.004 0.035" mass="0.05"/>
                    <body name="hand_l_distal_link" pos="0 0 0.07" gravcomp="1">
                      <joint name="hand_l_distal_joint" class="finger" axis="1 0 0"
                             range="-1.24 0.798"/>
                      <geom name="hand_l_distal_body" class="finger_l" size="0.011 0.006 0.024"
                            pos="0.01675 0.005 0.022" mass="0.025"/>
                      <geom name="hand_l_pad" class="pad" size="0.011 0.003 0.02"
                            pos="0.01675 0.0145 0.025" mass="0.005"/>
                      <site name="hand_l_finger_tip_frame" pos="0.01675 0.01865 0.04289"
                            size="0.003" group="4"/>
                    </body>
                  </body>
                  <body name="hand_r_proximal_link" pos="-0.01675 0.0245 -0.0175" gravcomp="1">
                    <joint name="hand_r_proximal_joint" class="finger" axis="-1 0 0"
                           range="-0.798 1.24"/>
                    <geom name="hand_r_proximal_body" class="finger_r" size="0.011 0.005 0.035"
                          pos="0.01675 0.004 0.035" mass="0.05"/>
                    <body name="hand_r_distal_link" pos="0 0 0.07" gravcomp="1">
                      <joint name="hand_r_distal_joint" class="finger" axis="-1 0 0"
                             range="-1.24 0.798"/>
                      <geom name="hand_r_distal_body" class="finger_r" size="0.011 0.006 0.024"
                            pos="0.01675 -0.005 0.022" mass="0.025"/>
                      <geom name="hand_r_pad" class="pad" size="0.011 0.003 0.02"
                            pos="0.01675 -0.0145 0.025" mass="0.005"/>
                      <site name="hand_r_finger_tip_frame" pos="0.01675 -0.01865 0.04289"
                            size="0.003" group="4"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- URDF mimic joints: the torso rises at half the arm lift; both fingers follow the hand
         motor, and the distal links counter-rotate so that the pads stay nearly parallel. -->
    <joint name="torso_mimic" joint1="torso_lift_joint" joint2="arm_lift_joint"
           polycoef="0 0.5 0 0 0" solref="0.004 1"/>
    <joint name="hand_r_proximal_mimic" joint1="hand_r_proximal_joint" joint2="hand_motor_joint"
           polycoef="0 1 0 0 0" solref="0.004 1"/>
    <joint name="hand_l_distal_mimic" joint1="hand_l_distal_joint" joint2="hand_motor_joint"
           polycoef="-0.087 -1 0 0 0" solref="0.004 1"/>
    <joint name="hand_r_distal_mimic" joint1="hand_r_distal_joint" joint2="hand_motor_joint"
           polycoef="-0.087 -1 0 0 0" solref="0.004 1"/>
  </equality>

  <contact>
    <exclude body1="base_link" body2="arm_lift_link"/>
  </contact>

  <actuator>
    <!-- Position servos; forcerange from the URDF efforts, base gains stiff enough to push
         furniture (a 30 N load deflects the base by ~1.5 mm). -->
    <position name="base_x" joint="base_x" kp="20000" dampratio="1" forcerange="-600 600"/>
    <position name="base_y" joint="base_y" kp="20000" dampratio="1" forcerange="-600 600"/>
    <position name="base_yaw" joint="base_yaw" kp="3000" dampratio="1" forcerange="-300 300"/>
    <position name="arm_lift_joint" joint="arm_lift_joint" kp="20000" dampratio="1"
              forcerange="-300 300"/>
    <position name="arm_flex_joint" joint="arm_flex_joint" kp="1500" dampratio="1"
              forcerange="-100 100"/>
    <position name="arm_roll_joint" joint="arm_roll_joint" kp="300" dampratio="1"
              forcerange="-100 100"/>
    <position name="wrist_flex_joint" joint="wrist_flex_joint" kp="300" dampratio="1"
              forcerange="-100 100"/>
    <position name="wrist_roll_joint" joint="wrist_roll_joint" kp="150" dampratio="1"
              forcerange="-100 100"/>
    <position name="head_pan_joint" joint="head_pan_joint" kp="100" dampratio="1"
              forcerange="-100 100"/>
    <position name="head_tilt_joint" joint="head_tilt_joint" kp="100" dampratio="1"
              forcerange="-100 100"/>
    <position name="hand_motor_joint" joint="hand_motor_joint" kp="8" dampratio="1"
              forcerange="-2.5 2.5"/>
  </actuator>

  <keyframe>
    <!-- Arm up, hand pointing forward: HSR's "neutral" pose. -->
    <key name="home"
         qpos="0 0 0  0  0 0  0  0 0 -1.57 0  1.0 -1.087  1.0 -1.087"
         ctrl="0 0 0  0 0 0 -1.57 0  0 0  1.0"/>
  </keyframe>
</mujoco>
