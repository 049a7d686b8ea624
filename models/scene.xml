<!--
  mjland scene: the heaving deck (platform.xml) and the quadrotor (quadrotor.xml).
  Physics timestep 0.002 s: five substeps per 0.01 s control period.
  Rendering: shadows off (they triple software render time without helping flow), even
  headlight + ambient lighting, near clip 0.0005 * extent(20 m) = 0.01 m so the deck is
  rendered with the feet on it, far clip 5 * 20 = 100 m.
-->
<mujoco model="mjland">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.81"/>
  <statistic extent="20" center="0 0 1"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <!-- offsamples 0: no multisampling; the camera sees a textured plane (mipmapped), so
         MSAA only costs render time (read-back waits for 4x the fragments). -->
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.55 0.55 0.55" specular="0 0 0"/>
    <map znear="0.0005" zfar="5"/>
  </visual>
  <include file="platform.xml"/>
  <include file="quadrotor.xml"/>
</mujoco>
