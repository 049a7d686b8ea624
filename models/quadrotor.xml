<!--
  mjland quadrotor: our own numbers, X frame, included by scene.xml.

  Frame: body x forward, y left, z up. The body origin IS the camera centre.
    mass            1.30 kg (explicit <inertial>; geoms carry no mass)
    inertia         Ixx = Iyy = 0.0150, Izz = 0.0270 kg m^2 (about the body origin axes)
    arm             0.23 m, centre to each rotor axis (b in the ground-effect formula)
    rotor spacing   0.23*sqrt(2) = 0.3253 m between adjacent rotors (d)
    rotor radius    0.13 m (R); rotor plane 0.03 m above the camera
    thrust          ctrl = out-of-ground-effect thrust, 0 .. 13 N per rotor
                    (hover 3.19 N per rotor, thrust/weight 4.1). The ground-effect
                    callback scales each rotor's actuator gain by zeta >= 1.
    yaw torque      0.016 N m per N of thrust (gear[5] = +-0.016); FL and RR spin
                    counter-clockwise seen from above (reaction torque -z), FR, RL clockwise
    feet            four spheres r = 0.015 m at (+-0.10, +-0.10, -0.085): the lowest foot
                    point is 0.100 m below the camera (camera height above the feet);
                    the feet and the core box collide, legs, arms, rotors are visual only
    camera `down`   at the body origin, default MuJoCo orientation: looks along body -z,
                    image +u (columns, right) = body +x, image up = body +y (so image +v,
                    rows downward = body -y). fovy = 60 deg (vertical); at W x H pixels
                    f_px = (H/2)/tan(30 deg) = 0.866 H. Near clip 0.01 m (scene.xml).
    sites           all in group 5 (not rendered by default: the camera must see only the deck)
    IMU             site `imu` at the body origin: gyro `gyro` (rad/s, body axes),
                    accelerometer `accel` (m/s^2, body axes, reads +g when at rest)
-->
<mujoco>
  <default>
    <default class="quad_visual">
      <geom contype="0" conaffinity="0" group="1" mass="0"/>
    </default>
    <default class="quad_collide">
      <geom contype="2" conaffinity="1" group="0" mass="0" condim="3" friction="0.8 0.02 0.001"/>
    </default>
  </default>

  <asset>
    <material name="quad_body" rgba="0.15 0.15 0.18 1"/>
    <material name="quad_arm" rgba="0.35 0.35 0.38 1"/>
    <material name="rotor_front" rgba="0.9 0.3 0.2 0.5"/>
    <material name="rotor_back" rgba="0.2 0.4 0.9 0.5"/>
    <material name="foot" rgba="0.9 0.8 0.1 1"/>
  </asset>

  <worldbody>
    <body name="quad" pos="0 0 3">
      <freejoint name="quad_free"/>
      <inertial pos="0 0 0" mass="1.3" diaginertia="0.015 0.015 0.027"/>
      <camera name="down" pos="0 0 0" fovy="60"/>
      <site name="imu" pos="0 0 0" size="0.005" group="5"/>
      <geom name="core" class="quad_collide" type="box" pos="0 0 0.03" size="0.06 0.06 0.02"
            material="quad_body"/>
      <geom name="arm_fl_rr" class="quad_visual" type="capsule" size="0.008"
            fromto="0.1626 0.1626 0.03 -0.1626 -0.1626 0.03" material="quad_arm"/>
      <geom name="arm_fr_rl" class="quad_visual" type="capsule" size="0.008"
            fromto="0.1626 -0.1626 0.03 -0.1626 0.1626 0.03" material="quad_arm"/>
      <geom name="rotor_disc_fl" class="quad_visual" type="cylinder" pos="0.1626 0.1626 0.04"
            size="0.13 0.002" material="rotor_front"/>
      <geom name="rotor_disc_fr" class="quad_visual" type="cylinder" pos="0.1626 -0.1626 0.04"
            size="0.13 0.002" material="rotor_front"/>
      <geom name="rotor_disc_rl" class="quad_visual" type="cylinder" pos="-0.1626 0.1626 0.04"
            size="0.13 0.002" material="rotor_back"/>
      <geom name="rotor_disc_rr" class="quad_visual" type="cylinder" pos="-0.1626 -0.1626 0.04"
            size="0.13 0.002" material="rotor_back"/>
      <geom name="leg_fl" class="quad_visual" type="capsule" size="0.006"
            fromto="0.05 0.05 0.01 0.1 0.1 -0.085" material="quad_arm"/>
      <geom name="leg_fr" class="quad_visual" type="capsule" size="0.006"
            fromto="0.05 -0.05 0.01 0.1 -0.1 -0.085" material="quad_arm"/>
      <geom name="leg_rl" class="quad_visual" type="capsule" size="0.006"
            fromto="-0.05 0.05 0.01 -0.1 0.1 -0.085" material="quad_arm"/>
      <geom name="leg_rr" class="quad_visual" type="capsule" size="0.006"
            fromto="-0.05 -0.05 0.01 -0.1 -0.1 -0.085" material="quad_arm"/>
      <geom name="foot_fl" class="quad_collide" type="sphere" pos="0.1 0.1 -0.085" size="0.015"
            material="foot"/>
      <geom name="foot_fr" class="quad_collide" type="sphere" pos="0.1 -0.1 -0.085" size="0.015"
            material="foot"/>
      <geom name="foot_rl" class="quad_collide" type="sphere" pos="-0.1 0.1 -0.085" size="0.015"
            material="foot"/>
      <geom name="foot_rr" class="quad_collide" type="sphere" pos="-0.1 -0.1 -0.085" size="0.015"
            material="foot"/>
      <site name="rotor_fl" pos="0.1626 0.1626 0.03" size="0.01" group="5"/>
      <site name="rotor_fr" pos="0.1626 -0.1626 0.03" size="0.01" group="5"/>
      <site name="rotor_rl" pos="-0.1626 0.1626 0.03" size="0.01" group="5"/>
      <site name="rotor_rr" pos="-0.1626 -0.1626 0.03" size="0.01" group="5"/>
    </body>
  </worldbody>

  <actuator>
    <!-- ctrl: out-of-ground-effect thrust (N); gain = zeta set by the ground-effect callback -->
    <motor name="thrust_fl" site="rotor_fl" gear="0 0 1 0 0 -0.016" ctrllimited="true" ctrlrange="0 13"/>
    <motor name="thrust_fr" site="rotor_fr" gear="0 0 1 0 0 0.016" ctrllimited="true" ctrlrange="0 13"/>
    <motor name="thrust_rl" site="rotor_rl" gear="0 0 1 0 0 0.016" ctrllimited="true" ctrlrange="0 13"/>
    <motor name="thrust_rr" site="rotor_rr" gear="0 0 1 0 0 -0.016" ctrllimited="true" ctrlrange="0 13"/>
  </actuator>

  <sensor>
    <gyro name="gyro" site="imu"/>
    <accelerometer name="accel" site="imu"/>
  </sensor>
</mujoco>
