<!-- Unitree A1, written for ftquad from the published figures of Unitree's A1 description (as in its URDF).
     Primitive collision shapes, limited hinge joints, one torque motor per joint.
     Joint order: FR, FL, RR, RL x (hip, thigh, calf). -->
<mujoco model="a1">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <default>
    <joint damping="0.01" armature="0.01"/>
    <geom contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" rgba="0.2 0.2 0.2 1"/>
    <motor ctrlrange="-33.5 33.5"/>
    <default class="hip">
      <joint axis="1 0 0" range="-0.802851 0.802851"/>
    </default>
    <default class="thigh">
      <joint axis="0 1 0" range="-1.0472 4.18879"/>
      <geom type="capsule" size="0.015" fromto="0 0 0 0 0 -0.18"/>
    </default>
    <default class="calf">
      <joint axis="0 1 0" range="-2.69653 -0.916298"/>
      <geom type="capsule" size="0.01" fromto="0 0 0 0 0 -0.18"/>
    </default>
    <default class="foot">
      <geom type="sphere" size="0.02" pos="0 0 -0.2" rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>

  <worldbody>
    <body name="trunk" pos="0 0 0.42">
      <freejoint name="root"/>
      <inertial pos="0 0.0041 -0.0005" mass="4.713"
                fullinertia="0.0158533 0.0377999 0.0456542 -3.66e-5 -6.11e-5 -2.75e-5"/>
      <geom name="trunk" type="box" size="0.1335 0.097 0.057"/>
      <site name="imu" pos="0 0 0"/>

      <body name="FR_hip" pos="0.183 -0.047 0">
        <inertial pos="-0.003311 -0.000635 3.1e-5" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
        <joint name="FR_hip" class="hip"/>
        <geom name="FR_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="FR_thigh" pos="0 -0.08505 0">
          <inertial pos="-0.003237 0.022327 -0.027326" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
          <joint name="FR_thigh" class="thigh"/>
          <geom name="FR_thigh" class="thigh"/>
          <body name="FR_calf" pos="0 0 -0.2">
            <inertial pos="0.00472659 0 -0.131975" mass="0.226" diaginertia="0.00340344 0.00339393 3.54834e-5"/>
            <joint name="FR_calf" class="calf"/>
            <geom name="FR_calf" class="calf"/>
            <geom name="FR_foot" class="foot"/>
          </body>
        </body>
      </body>

      <body name="FL_hip" pos="0.183 0.047 0">
        <inertial pos="-0.003311 0.000635 3.1e-5" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
        <joint name="FL_hip" class="hip"/>
        <geom name="FL_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="FL_thigh" pos="0 0.08505 0">
          <inertial pos="-0.003237 -0.022327 -0.027326" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
          <joint name="FL_thigh" class="thigh"/>
          <geom name="FL_thigh" class="thigh"/>
          <body name="FL_calf" pos="0 0 -0.2">
            <inertial pos="0.00472659 0 -0.131975" mass="0.226" diaginertia="0.00340344 0.00339393 3.54834e-5"/>
            <joint name="FL_calf" class="calf"/>
            <geom name="FL_calf" class="calf"/>
            <geom name="FL_foot" class="foot"/>
          </body>
        </body>
      </body>

      <body name="RR_hip" pos="-0.183 -0.047 0">
        <inertial pos="0.003311 -0.000635 3.1e-5" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
        <joint name="RR_hip" class="hip"/>
        <geom name="RR_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="RR_thigh" pos="0 -0.08505 0">
          <inertial pos="-0.003237 0.022327 -0.027326" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
          <joint name="RR_thigh" class="thigh"/>
          <geom name="RR_thigh" class="thigh"/>
          <body name="RR_calf" pos="0 0 -0.2">
            <inertial pos="0.00472659 0 -0.131975" mass="0.226" diaginertia="0.00340344 0.00339393 3.54834e-5"/>
            <joint name="RR_calf" class="calf"/>
            <geom name="RR_calf" class="calf"/>
            <geom name="RR_foot" class="foot"/>
          </body>
        </body>
      </body>

      <body name="RL_hip" pos="-0.183 0.047 0">
        <inertial pos="0.003311 0.000635 3.1e-5" mass="0.696" diaginertia="0.000807752 0.00055293 0.000468983"/>
        <joint name="RL_hip" class="hip"/>
        <geom name="RL_hip" type="cylinder" size="0.046 0.02" zaxis="0 1 0"/>
        <body name="RL_thigh" pos="0 0.08505 0">
          <inertial pos="-0.003237 -0.022327 -0.027326" mass="1.013" diaginertia="0.00555739 0.00513936 0.00133944"/>
          <joint name="RL_thigh" class="thigh"/>
          <geom name="RL_thigh" class="thigh"/>
          <body name="RL_calf" pos="0 0 -0.2">
            <inertial pos="0.00472659 0 -0.131975" mass="0.226" diaginertia="0.00340344 0.00339393 3.54834e-5"/>
            <joint name="RL_calf" class="calf"/>
            <geom name="RL_calf" class="calf"/>
            <geom name="RL_foot" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="FR_hip" joint="FR_hip"/>
    <motor name="FR_thigh" joint="FR_thigh"/>
    <motor name="FR_calf" joint="FR_calf"/>
    <motor name="FL_hip" joint="FL_hip"/>
    <motor name="FL_thigh" joint="FL_thigh"/>
    <motor name="FL_calf" joint="FL_calf"/>
    <motor name="RR_hip" joint="RR_hip"/>
    <motor name="RR_thigh" joint="RR_thigh"/>
    <motor name="RR_calf" joint="RR_calf"/>
    <motor name="RL_hip" joint="RL_hip"/>
    <motor name="RL_thigh" joint="RL_thigh"/>
    <motor name="RL_calf" joint="RL_calf"/>
  </actuator>
</mujoco>
