<!--
  hrp2c: an HRP-2-class humanoid (30 actuated hinge joints + a free-floating pelvis).
  Not the real HRP-2 model (which is not public): dimensions, masses and joint limits are
  HRP-2-scale figures documented, with their sources, in README.md next to this file.
  Frames: world z up; robot x forward, y left. Zero joint angles = straight legs, arms down.
  Only the robot: the floor, the lights and the sky belong to the world it is attached to
  (vigil.world, docs/world.md).
-->
<mujoco model="hrp2c">
  <compiler angle="degree" autolimits="true" inertiafromgeom="true"/>
  <option timestep="0.005" gravity="0 0 -9.81"/>

  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>

  <asset>
    <material name="shell" rgba="0.85 0.86 0.90 1"/>
    <material name="joint" rgba="0.25 0.32 0.55 1"/>
    <material name="sole" rgba="0.15 0.15 0.15 1"/>
    <material name="visor" rgba="0.10 0.10 0.12 1"/>
  </asset>

  <custom>
    <numeric name="sole_size" size="2" data="0.24 0.14"/>
    <text name="root_body" data="pelvis"/>
  </custom>

  <default>
    <joint type="hinge" damping="2" armature="0.1"/>
    <geom contype="0" conaffinity="0" material="shell"/>
    <site size="0.01" rgba="1 0.2 0.2 1" group="3"/>
    <position kp="400" kv="10" inheritrange="1" forcerange="-200 200"/>
    <default class="leg">
      <position kp="1500" kv="40" forcerange="-300 300"/>
    </default>
    <default class="arm">
      <position kp="200" kv="5" forcerange="-100 100"/>
    </default>
    <default class="link">
      <geom material="joint"/>
    </default>
    <default class="foot">
      <geom contype="1" conaffinity="1" material="sole" friction="1 0.005 0.0001"/>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 0.705">
      <freejoint name="root"/>
      <!-- the inertial measurement unit (gyro, accelerometer), in the waist like HRP-2's -->
      <site name="imu" pos="0 0 0.08"/>
      <geom name="waist" type="box" size="0.10 0.13 0.09" pos="0 0 0.08" mass="7.4"/>
      <geom name="lower_torso" type="box" size="0.08 0.10 0.09" pos="0 0 0.25" mass="3.0"/>

      <!-- right leg -->
      <body name="right_hip_yaw_link" pos="0 -0.095 0">
        <joint name="right_hip_yaw" axis="0 0 1" range="-45 30"/>
        <geom class="link" type="cylinder" size="0.045 0.03" pos="0 0 -0.01" mass="0.8"/>
        <body name="right_hip_roll_link">
          <joint name="right_hip_roll" axis="1 0 0" range="-35 28"/>
          <geom class="link" type="capsule" size="0.04 0.04" quat="0.7071068 0 0.7071068 0" mass="0.8"/>
          <body name="right_thigh">
            <joint name="right_hip_pitch" axis="0 1 0" range="-125 42"/>
            <geom type="capsule" fromto="0 0 -0.03 0 0 -0.27" size="0.055" mass="3.8"/>
            <body name="right_shank" pos="0 0 -0.30">
              <joint name="right_knee" axis="0 1 0" range="-2 150"/>
              <geom class="link" type="capsule" size="0.045 0.035" quat="0.7071068 0.7071068 0 0" mass="0.4"/>
              <geom type="capsule" fromto="0 0 -0.04 0 0 -0.27" size="0.05" mass="2.2"/>
              <body name="right_ankle_pitch_link" pos="0 0 -0.30">
                <joint name="right_ankle_pitch" axis="0 1 0" range="-75 42"/>
                <geom class="link" type="capsule" size="0.035 0.03" quat="0.7071068 0.7071068 0 0" mass="0.5"/>
                <body name="right_foot_link">
                  <joint name="right_ankle_roll" axis="1 0 0" range="-20 35"/>
                  <geom type="box" size="0.05 0.045 0.035" pos="0 0 -0.055" mass="1.2"/>
                  <!-- the sole plate below the 6-axis force/torque sensor (site right_ft, at
                       the plate's top, 0.085 m under the ankle axes), welded to the foot -->
                  <body name="right_sole_link" pos="0 0 -0.085">
                    <geom name="right_sole" class="foot" type="box" size="0.12 0.07 0.01" pos="0 0 -0.01" mass="0.3"/>
                    <site name="right_foot" pos="0 0 -0.02" type="box" size="0.12 0.07 0.001"/>
                    <site name="right_ft" pos="0 0 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- left leg: the right leg mirrored in y (roll and yaw limits mirrored) -->
      <body name="left_hip_yaw_link" pos="0 0.095 0">
        <joint name="left_hip_yaw" axis="0 0 1" range="-30 45"/>
        <geom class="link" type="cylinder" size="0.045 0.03" pos="0 0 -0.01" mass="0.8"/>
        <body name="left_hip_roll_link">
          <joint name="left_hip_roll" axis="1 0 0" range="-28 35"/>
          <geom class="link" type="capsule" size="0.04 0.04" quat="0.7071068 0 0.7071068 0" mass="0.8"/>
          <body name="left_thigh">
            <joint name="left_hip_pitch" axis="0 1 0" range="-125 42"/>
            <geom type="capsule" fromto="0 0 -0.03 0 0 -0.27" size="0.055" mass="3.8"/>
            <body name="left_shank" pos="0 0 -0.30">
              <joint name="left_knee" axis="0 1 0" range="-2 150"/>
              <geom class="link" type="capsule" size="0.045 0.035" quat="0.7071068 0.7071068 0 0" mass="0.4"/>
              <geom type="capsule" fromto="0 0 -0.04 0 0 -0.27" size="0.05" mass="2.2"/>
              <body name="left_ankle_pitch_link" pos="0 0 -0.30">
                <joint name="left_ankle_pitch" axis="0 1 0" range="-75 42"/>
                <geom class="link" type="capsule" size="0.035 0.03" quat="0.7071068 0.7071068 0 0" mass="0.5"/>
                <body name="left_foot_link">
                  <joint name="left_ankle_roll" axis="1 0 0" range="-35 20"/>
                  <geom type="box" size="0.05 0.045 0.035" pos="0 0 -0.055" mass="1.2"/>
                  <!-- the sole plate below the 6-axis force/torque sensor (site left_ft, at
                       the plate's top, 0.085 m under the ankle axes), welded to the foot -->
                  <body name="left_sole_link" pos="0 0 -0.085">
                    <geom name="left_sole" class="foot" type="box" size="0.12 0.07 0.01" pos="0 0 -0.01" mass="0.3"/>
                    <site name="left_foot" pos="0 0 -0.02" type="box" size="0.12 0.07 0.001"/>
                    <site name="left_ft" pos="0 0 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- chest, neck, head -->
      <body name="chest_yaw_link" pos="0.032 0 0.3507">
        <joint name="chest_yaw" axis="0 0 1" range="-45 45"/>
        <geom class="link" type="cylinder" size="0.07 0.02" mass="1.0"/>
        <body name="chest">
          <joint name="chest_pitch" axis="0 1 0" range="-5 60"/>
          <geom name="torso" type="box" size="0.12 0.17 0.14" pos="-0.02 0 0.14" mass="13.0"/>
          <geom name="backpack" type="box" size="0.04 0.14 0.12" pos="-0.16 0 0.14" mass="1.0"/>
          <body name="neck_yaw_link" pos="-0.007 0 0.2973">
            <joint name="neck_yaw" axis="0 0 1" range="-45 45"/>
            <geom class="link" type="cylinder" size="0.035 0.02" pos="0 0 -0.005" mass="0.3"/>
            <body name="head">
              <joint name="neck_pitch" axis="0 1 0" range="-30 45"/>
              <geom name="skull" type="box" size="0.10 0.09 0.09" pos="0 0 0.095" mass="2.7"/>
              <geom name="visor" type="box" size="0.01 0.07 0.03" pos="0.095 0 0.11" material="visor" mass="0"/>
              <camera name="head_camera" pos="0.106 0 0.11" xyaxes="0 -1 0 0 0 1" fovy="60"
                      resolution="320 240"/>
              <site name="gaze" pos="0.106 0 0.11"/>
            </body>
          </body>

          <!-- right arm -->
          <body name="right_shoulder_pitch_link" pos="0.008 -0.25 0.1746">
            <joint name="right_shoulder_pitch" axis="0 1 0" range="-180 60"/>
            <geom class="link" type="sphere" size="0.055" mass="0.8"/>
            <body name="right_shoulder_roll_link">
              <joint name="right_shoulder_roll" axis="1 0 0" range="-95 10"/>
              <geom class="link" type="capsule" size="0.04 0.02" pos="0 0 -0.05" mass="0.6"/>
              <body name="right_upper_arm">
                <joint name="right_shoulder_yaw" axis="0 0 1" range="-95 95"/>
                <geom type="capsule" fromto="0 0 -0.08 0 0 -0.22" size="0.045" mass="1.4"/>
                <body name="right_forearm" pos="0 0 -0.25">
                  <joint name="right_elbow" axis="0 1 0" range="-132 0"/>
                  <geom class="link" type="capsule" size="0.04 0.03" quat="0.7071068 0.7071068 0 0" mass="0.3"/>
                  <geom type="capsule" fromto="0 0 -0.04 0 0 -0.21" size="0.04" mass="0.6"/>
                  <body name="right_wrist_yaw_link" pos="0 0 -0.25">
                    <joint name="right_wrist_yaw" axis="0 0 1" range="-160 160"/>
                    <geom class="link" type="cylinder" size="0.032 0.015" pos="0 0 0.01" mass="0.3"/>
                    <body name="right_wrist_pitch_link">
                      <joint name="right_wrist_pitch" axis="0 1 0" range="-90 90"/>
                      <geom class="link" type="sphere" size="0.03" mass="0.3"/>
                      <body name="right_hand">
                        <joint name="right_wrist_roll" axis="1 0 0" range="-90 90"/>
                        <geom type="box" size="0.02 0.045 0.06" pos="0 0 -0.075" mass="0.5"/>
                        <site name="right_hand" pos="0 0 -0.12"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <!-- left arm: the right arm mirrored in y -->
          <body name="left_shoulder_pitch_link" pos="0.008 0.25 0.1746">
            <joint name="left_shoulder_pitch" axis="0 1 0" range="-180 60"/>
            <geom class="link" type="sphere" size="0.055" mass="0.8"/>
            <body name="left_shoulder_roll_link">
              <joint name="left_shoulder_roll" axis="1 0 0" range="-10 95"/>
              <geom class="link" type="capsule" size="0.04 0.02" pos="0 0 -0.05" mass="0.6"/>
              <body name="left_upper_arm">
                <joint name="left_shoulder_yaw" axis="0 0 1" range="-95 95"/>
                <geom type="capsule" fromto="0 0 -0.08 0 0 -0.22" size="0.045" mass="1.4"/>
                <body name="left_forearm" pos="0 0 -0.25">
                  <joint name="left_elbow" axis="0 1 0" range="-132 0"/>
                  <geom class="link" type="capsule" size="0.04 0.03" quat="0.7071068 0.7071068 0 0" mass="0.3"/>
                  <geom type="capsule" fromto="0 0 -0.04 0 0 -0.21" size="0.04" mass="0.6"/>
                  <body name="left_wrist_yaw_link" pos="0 0 -0.25">
                    <joint name="left_wrist_yaw" axis="0 0 1" range="-160 160"/>
                    <geom class="link" type="cylinder" size="0.032 0.015" pos="0 0 0.01" mass="0.3"/>
                    <body name="left_wrist_pitch_link">
                      <joint name="left_wrist_pitch" axis="0 1 0" range="-90 90"/>
                      <geom class="link" type="sphere" size="0.03" mass="0.3"/>
                      <body name="left_hand">
                        <joint name="left_wrist_roll" axis="1 0 0" range="-90 90"/>
                        <geom type="box" size="0.02 0.045 0.06" pos="0 0 -0.075" mass="0.5"/>
                        <site name="left_hand" pos="0 0 -0.12"/>
                      </body>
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

  <!-- Joint servos: position actuators (kp N·m/rad, kv N·m·s/rad) with torque limits
       (forcerange, N·m): 300 for the legs, 200 for the chest, 100 for the arms, 30 for the
       neck and the wrists (README.md, "Joint servos"). Kinematic mode only renders the model;
       dynamic mode steps them (docs/dynamics.md). -->
  <actuator>
    <position class="leg" name="right_hip_yaw" joint="right_hip_yaw"/>
    <position class="leg" name="right_hip_roll" joint="right_hip_roll"/>
    <position class="leg" name="right_hip_pitch" joint="right_hip_pitch"/>
    <position class="leg" name="right_knee" joint="right_knee"/>
    <position class="leg" name="right_ankle_pitch" joint="right_ankle_pitch"/>
    <position class="leg" name="right_ankle_roll" joint="right_ankle_roll"/>
    <position class="leg" name="left_hip_yaw" joint="left_hip_yaw"/>
    <position class="leg" name="left_hip_roll" joint="left_hip_roll"/>
    <position class="leg" name="left_hip_pitch" joint="left_hip_pitch"/>
    <position class="leg" name="left_knee" joint="left_knee"/>
    <position class="leg" name="left_ankle_pitch" joint="left_ankle_pitch"/>
    <position class="leg" name="left_ankle_roll" joint="left_ankle_roll"/>
    <position name="chest_yaw" joint="chest_yaw"/>
    <position name="chest_pitch" joint="chest_pitch"/>
    <position name="neck_yaw" joint="neck_yaw" forcerange="-30 30"/>
    <position name="neck_pitch" joint="neck_pitch" forcerange="-30 30"/>
    <position class="arm" name="right_shoulder_pitch" joint="right_shoulder_pitch"/>
    <position class="arm" name="right_shoulder_roll" joint="right_shoulder_roll"/>
    <position class="arm" name="right_shoulder_yaw" joint="right_shoulder_yaw"/>
    <position class="arm" name="right_elbow" joint="right_elbow"/>
    <position class="arm" name="right_wrist_yaw" joint="right_wrist_yaw" forcerange="-30 30"/>
    <position class="arm" name="right_wrist_pitch" joint="right_wrist_pitch" forcerange="-30 30"/>
    <position class="arm" name="right_wrist_roll" joint="right_wrist_roll" forcerange="-30 30"/>
    <position class="arm" name="left_shoulder_pitch" joint="left_shoulder_pitch"/>
    <position class="arm" name="left_shoulder_roll" joint="left_shoulder_roll"/>
    <position class="arm" name="left_shoulder_yaw" joint="left_shoulder_yaw"/>
    <position class="arm" name="left_elbow" joint="left_elbow"/>
    <position class="arm" name="left_wrist_yaw" joint="left_wrist_yaw" forcerange="-30 30"/>
    <position class="arm" name="left_wrist_pitch" joint="left_wrist_pitch" forcerange="-30 30"/>
    <position class="arm" name="left_wrist_roll" joint="left_wrist_roll" forcerange="-30 30"/>
  </actuator>

  <!-- What the robot senses (docs/dynamics.md): encoders, the waist IMU, the ankle
       force/torque sensors. Order = sensordata order. -->
  <sensor>
    <jointpos name="right_hip_yaw_pos" joint="right_hip_yaw"/>
    <jointpos name="right_hip_roll_pos" joint="right_hip_roll"/>
    <jointpos name="right_hip_pitch_pos" joint="right_hip_pitch"/>
    <jointpos name="right_knee_pos" joint="right_knee"/>
    <jointpos name="right_ankle_pitch_pos" joint="right_ankle_pitch"/>
    <jointpos name="right_ankle_roll_pos" joint="right_ankle_roll"/>
    <jointpos name="left_hip_yaw_pos" joint="left_hip_yaw"/>
    <jointpos name="left_hip_roll_pos" joint="left_hip_roll"/>
    <jointpos name="left_hip_pitch_pos" joint="left_hip_pitch"/>
    <jointpos name="left_knee_pos" joint="left_knee"/>
    <jointpos name="left_ankle_pitch_pos" joint="left_ankle_pitch"/>
    <jointpos name="left_ankle_roll_pos" joint="left_ankle_roll"/>
    <jointpos name="chest_yaw_pos" joint="chest_yaw"/>
    <jointpos name="chest_pitch_pos" joint="chest_pitch"/>
    <jointpos name="neck_yaw_pos" joint="neck_yaw"/>
    <jointpos name="neck_pitch_pos" joint="neck_pitch"/>
    <jointpos name="right_shoulder_pitch_pos" joint="right_shoulder_pitch"/>
    <jointpos name="right_shoulder_roll_pos" joint="right_shoulder_roll"/>
    <jointpos name="right_shoulder_yaw_pos" joint="right_shoulder_yaw"/>
    <jointpos name="right_elbow_pos" joint="right_elbow"/>
    <jointpos name="right_wrist_yaw_pos" joint="right_wrist_yaw"/>
    <jointpos name="right_wrist_pitch_pos" joint="right_wrist_pitch"/>
    <jointpos name="right_wrist_roll_pos" joint="right_wrist_roll"/>
    <jointpos name="left_shoulder_pitch_pos" joint="left_shoulder_pitch"/>
    <jointpos name="left_shoulder_roll_pos" joint="left_shoulder_roll"/>
    <jointpos name="left_shoulder_yaw_pos" joint="left_shoulder_yaw"/>
    <jointpos name="left_elbow_pos" joint="left_elbow"/>
    <jointpos name="left_wrist_yaw_pos" joint="left_wrist_yaw"/>
    <jointpos name="left_wrist_pitch_pos" joint="left_wrist_pitch"/>
    <jointpos name="left_wrist_roll_pos" joint="left_wrist_roll"/>
    <jointvel name="right_hip_yaw_vel" joint="right_hip_yaw"/>
    <jointvel name="right_hip_roll_vel" joint="right_hip_roll"/>
    <jointvel name="right_hip_pitch_vel" joint="right_hip_pitch"/>
    <jointvel name="right_knee_vel" joint="right_knee"/>
    <jointvel name="right_ankle_pitch_vel" joint="right_ankle_pitch"/>
    <jointvel name="right_ankle_roll_vel" joint="right_ankle_roll"/>
    <jointvel name="left_hip_yaw_vel" joint="left_hip_yaw"/>
    <jointvel name="left_hip_roll_vel" joint="left_hip_roll"/>
    <jointvel name="left_hip_pitch_vel" joint="left_hip_pitch"/>
    <jointvel name="left_knee_vel" joint="left_knee"/>
    <jointvel name="left_ankle_pitch_vel" joint="left_ankle_pitch"/>
    <jointvel name="left_ankle_roll_vel" joint="left_ankle_roll"/>
    <jointvel name="chest_yaw_vel" joint="chest_yaw"/>
    <jointvel name="chest_pitch_vel" joint="chest_pitch"/>
    <jointvel name="neck_yaw_vel" joint="neck_yaw"/>
    <jointvel name="neck_pitch_vel" joint="neck_pitch"/>
    <jointvel name="right_shoulder_pitch_vel" joint="right_shoulder_pitch"/>
    <jointvel name="right_shoulder_roll_vel" joint="right_shoulder_roll"/>
    <jointvel name="right_shoulder_yaw_vel" joint="right_shoulder_yaw"/>
    <jointvel name="right_elbow_vel" joint="right_elbow"/>
    <jointvel name="right_wrist_yaw_vel" joint="right_wrist_yaw"/>
    <jointvel name="right_wrist_pitch_vel" joint="right_wrist_pitch"/>
    <jointvel name="right_wrist_roll_vel" joint="right_wrist_roll"/>
    <jointvel name="left_shoulder_pitch_vel" joint="left_shoulder_pitch"/>
    <jointvel name="left_shoulder_roll_vel" joint="left_shoulder_roll"/>
    <jointvel name="left_shoulder_yaw_vel" joint="left_shoulder_yaw"/>
    <jointvel name="left_elbow_vel" joint="left_elbow"/>
    <jointvel name="left_wrist_yaw_vel" joint="left_wrist_yaw"/>
    <jointvel name="left_wrist_pitch_vel" joint="left_wrist_pitch"/>
    <jointvel name="left_wrist_roll_vel" joint="left_wrist_roll"/>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <force name="right_ft_force" site="right_ft"/>
    <torque name="right_ft_torque" site="right_ft"/>
    <force name="left_ft_force" site="left_ft"/>
    <torque name="left_ft_torque" site="left_ft"/>
  </sensor>

  <!-- HRP-2's half-sitting pose (degrees: legs 0 0 -26 50 -24 0; arms 15 -+10 0 -30 0 0 0),
       pelvis at 0.648702 m so that the soles touch the floor. Joint order = qpos order. -->
  <keyframe>
    <key name="home"
         qpos="0 0 0.648702 1 0 0 0
               0 0 -0.453786 0.872665 -0.418879 0
               0 0 -0.453786 0.872665 -0.418879 0
               0 0 0 0
               0.261799 -0.174533 0 -0.523599 0 0 0
               0.261799 0.174533 0 -0.523599 0 0 0"
         ctrl="0 0 -0.453786 0.872665 -0.418879 0
               0 0 -0.453786 0.872665 -0.418879 0
               0 0 0 0
               0.261799 -0.174533 0 -0.523599 0 0 0
               0.261799 0.174533 0 -0.523599 0 0 0"/>
    <!-- The walking posture (vigil's stepper starts from it and its posture level holds it when
         present): half-sitting with the arms in, so that the body stays inside the planner's
         disc (README.md, "Walking posture and extent"). Arms as half-sitting (shoulder pitch
         15, elbow -30, so the CoM stays where it was) but rolled 2 towards the body instead of
         10 away from it, and the hand turned 90 about the forearm (wrist yaw) so that its thin
         side faces the thigh (degrees). -->
    <key name="walk"
         qpos="0 0 0.648702 1 0 0 0
               0 0 -0.453786 0.872665 -0.418879 0
               0 0 -0.453786 0.872665 -0.418879 0
               0 0 0 0
               0.261799 0.034907 0 -0.523599 1.570796 0 0
               0.261799 -0.034907 0 -0.523599 -1.570796 0 0"
         ctrl="0 0 -0.453786 0.872665 -0.418879 0
               0 0 -0.453786 0.872665 -0.418879 0
               0 0 0 0
               0.261799 0.034907 0 -0.523599 1.570796 0 0
               0.261799 -0.034907 0 -0.523599 -1.570796 0 0"/>
  </keyframe>
</mujoco>
