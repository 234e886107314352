<!-- Ballbot Rezero for MuJoCo (amc-sim --engine mujoco): the physics that
     AMC's model (components/model/.../ballbot.hpp) leaves out -- a ball that
     rolls on the floor through a soft contact with friction, that can slip and
     spin about the vertical -- with the parameters of rezero.toml, which names
     this file. The consistency test (test/sim/mujoco_consistency_test.cpp)
     checks that under rolling without slip both give the same accelerations,
     so a number changed here and not there (or there and not here) fails it.

     Frames: the world z axis up. The ball is a free body; the upper body
     hangs on a ball joint at the ball's centre, its frame the model's body
     frame (R = Rz(th_z) Ry(th_y) Rx(th_x) from the world), its centre of mass
     at (o_x, o_y, l) = (0, 0, 0.1956) m in it.

     Motors: omniwheel i (azimuth beta_i = 0, 120, 240 deg about body z,
     zenith angle alpha = 45 deg, d_i = (-cos a cos b_i, -cos a sin b_i, sin a))
     turns at omega_i = (r_k / r_w) d_i . (R^T omega_ball - omega_body). By
     virtual power its torque tau_i acts on the joint's relative rotation (the
     body's angular velocity relative to the ball, in body axes) as the torque
     -(r_k / r_w) d_i tau_i: the gear of motor i, with r_k / r_w = 0.125 / 0.064.
     Wheel and motor inertia are neglected, as in the model. -->
<mujoco model="rezero">
  <compiler angle="radian" autolimits="true"/>
  <!-- 2 kHz, two steps per amc-sim step of 1 ms. Elliptic friction cones
       with impratio 10 keep the soft contact from creeping when it should
       stick. -->
  <option timestep="0.0005" gravity="0 0 -9.81" integrator="Euler" cone="elliptic" impratio="10"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <!-- The floor. condim 4: sliding friction (mu = 1) and torsional friction
         (0.01 m, ~2 N m at Rezero's weight) against the ball's spin; no
         rolling friction. solref: a 10 ms contact time constant, critically
         damped (a hard floor; the sweep in README "Running on MuJoCo" softens it). -->
    <geom name="floor" type="plane" size="0 0 0.05" condim="4" friction="1 0.01 0" solref="0.01 1"/>
    <body name="ball" pos="0 0 0.125">
      <freejoint name="ball"/>
      <!-- m_k, I_k (isotropic) -->
      <inertial pos="0 0 0" mass="2.65" diaginertia="0.0166 0.0166 0.0166"/>
      <geom name="ball" type="sphere" size="0.125" condim="4" friction="1 0.01 0" solref="0.01 1" rgba="0.8 0.3 0.2 1"/>
      <body name="body" pos="0 0 0">
        <joint name="body" type="ball"/>
        <!-- m_a; l; I_ax, I_ay, I_az about the centre of mass -->
        <inertial pos="0 0 0.1956" mass="18.66" diaginertia="1.80 1.8037 0.166703"/>
        <!-- For viewing only: no collisions. -->
        <geom type="cylinder" fromto="0 0 0.16 0 0 0.9" size="0.09" contype="0" conaffinity="0" rgba="0.6 0.6 0.7 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- -(r_k / r_w) d_i, i = 1, 2, 3 -->
    <motor name="motor_1" joint="body" gear="1.38106793 0 -1.38106793"/>
    <motor name="motor_2" joint="body" gear="-0.690533966 1.19603991 -1.38106793"/>
    <motor name="motor_3" joint="body" gear="-0.690533966 -1.19603991 -1.38106793"/>
  </actuator>
</mujoco>
