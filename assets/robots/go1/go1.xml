<!-- Unitree Go1, written for ftquad from Unitree's published Go1 description (the link
     offsets, masses, centres of mass, inertias, joint ranges and motor limits of its URDF,
     go1_description in unitree_ros). Primitive collision shapes as for the A1; each calf body
     carries its foot's 0.06 kg (combined mass, centre of mass and inertia).
     Joint order: FR, FL, RR, RL x (hip, thigh, calf). -->
<mujoco model="go1">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <default>
    <joint damping="0.01" armature="0.01"/>
    <geom contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" rgba="0.25 0.25 0.25 1"/>
    <default class="hip">
      <joint axis="1 0 0" range="-0.863 0.863"/>
    </default>
    <default class="thigh">
      <joint axis="0 1 0" range="-0.686 4.501"/>
      <geom type="capsule" size="0.016" fromto="0 0 0 0 0 -0.19"/>
    </default>
    <default class="calf">
      <joint axis="0 1 0" range="-2.818 -0.888"/>
      <geom type="capsule" size="0.011" fromto="0 0 0 0 0 -0.19"/>
    </default>
    <default class="foot">
      <geom type="sphere" size="0.02" pos="0 0 -0.213" rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>

  <worldbody>
    <body name="trunk" pos="0 0 0.36">
      <freejoint name="root"/>
      <inertial pos="0.0223 0.002 -0.0005" mass="5.204"
                fullinertia="0.0168128557 0.063009565 0.0716547275 -0.0002296769 -0.0002945293 -0.0000418731"/>
      <geom name="trunk" type="box" size="0.1881 0.04675 0.057"/>
      <site name="imu" pos="-0.01592 -0.06659 -0.00617"/>

      <body name="FR_hip" pos="0.1881 -0.04675 0">
        <inertial pos="-0.005657 -0.008752 -0.000102" mass="0.68" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="FR_hip" class="hip"/>
        <geom name="FR_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="FR_thigh" pos="0 -0.08 0">
          <inertial pos="-0.003342 0.018054 -0.033451" mass="1.009" diaginertia="0.00443176 0.004485671 0.000740309"/>
          <joint name="FR_thigh" class="thigh"/>
          <geom name="FR_thigh" class="thigh"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00474 0.00108 -0.1394" mass="0.255" diaginertia="0.00277 0.00278 0.00005"/>
            <joint name="FR_calf" class="calf"/>
            <geom name="FR_calf" class="calf"/>
            <geom name="FR_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.1881 0.04675 0">
        <inertial pos="-0.005657 0.008752 -0.000102" mass="0.68" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="FL_hip" class="hip"/>
        <geom name="FL_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="FL_thigh" pos="0 0.08 0">
          <inertial pos="-0.003342 -0.018054 -0.033451" mass="1.009" diaginertia="0.00443176 0.004485671 0.000740309"/>
          <joint name="FL_thigh" class="thigh"/>
          <geom name="FL_thigh" class="thigh"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00474 0.00108 -0.1394" mass="0.255" diaginertia="0.00277 0.00278 0.00005"/>
            <joint name="FL_calf" class="calf"/>
            <geom name="FL_calf" class="calf"/>
            <geom name="FL_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1881 -0.04675 0">
        <inertial pos="0.005657 -0.008752 -0.000102" mass="0.68" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="RR_hip" class="hip"/>
        <geom name="RR_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="RR_thigh" pos="0 -0.08 0">
          <inertial pos="-0.003342 0.018054 -0.033451" mass="1.009" diaginertia="0.00443176 0.004485671 0.000740309"/>
          <joint name="RR_thigh" class="thigh"/>
          <geom name="RR_thigh" class="thigh"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00474 0.00108 -0.1394" mass="0.255" diaginertia="0.00277 0.00278 0.00005"/>
            <joint name="RR_calf" class="calf"/>
            <geom name="RR_calf" class="calf"/>
            <geom name="RR_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1881 0.04675 0">
        <inertial pos="0.005657 0.008752 -0.000102" mass="0.68" diaginertia="0.000469246 0.00080749 0.000552929"/>
        <joint name="RL_hip" class="hip"/>
        <geom name="RL_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="RL_thigh" pos="0 0.08 0">
          <inertial pos="-0.003342 -0.018054 -0.033451" mass="1.009" diaginertia="0.00443176 0.004485671 0.000740309"/>
          <joint name="RL_thigh" class="thigh"/>
          <geom name="RL_thigh" class="thigh"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00474 0.00108 -0.1394" mass="0.255" diaginertia="0.00277 0.00278 0.00005"/>
            <joint name="RL_calf" class="calf"/>
            <geom name="RL_calf" class="calf"/>
            <geom name="RL_foot" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="FR_hip" joint="FR_hip" ctrlrange="-23.7 23.7"/>
    <motor name="FR_thigh" joint="FR_thigh" ctrlrange="-23.7 23.7"/>
    <motor name="FR_calf" joint="FR_calf" ctrlrange="-35.55 35.55"/>
    <motor name="FL_hip" joint="FL_hip" ctrlrange="-23.7 23.7"/>
    <motor name="FL_thigh" joint="FL_thigh" ctrlrange="-23.7 23.7"/>
    <motor name="FL_calf" joint="FL_calf" ctrlrange="-35.55 35.55"/>
    <motor name="RR_hip" joint="RR_hip" ctrlrange="-23.7 23.7"/>
    <motor name="RR_thigh" joint="RR_thigh" ctrlrange="-23.7 23.7"/>
    <motor name="RR_calf" joint="RR_calf" ctrlrange="-35.55 35.55"/>
    <motor name="RL_hip" joint="RL_hip" ctrlrange="-23.7 23.7"/>
    <motor name="RL_thigh" joint="RL_thigh" ctrlrange="-23.7 23.7"/>
    <motor name="RL_calf" joint="RL_calf" ctrlrange="-35.55 35.55"/>
  </actuator>
</mujoco>
