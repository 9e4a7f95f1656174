<!-- Swimmer: three capsule links joined by two actuated hinges, moving in a plane through a viscous fluid,
     for mapg's swimmer task. Written for MuJoCo 2.2.2 in local coordinates, angles in degrees; every range
     states limited/ctrllimited. Each link is 35.6047 kg (capsule r 0.1, length 1, density 1000).
     No geom collides (contype/conaffinity 0): the fluid (density 4000, viscosity 0.1) does all the work. -->
<mujoco model="swimmer">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.01" density="4000" viscosity="0.1"/>
  <default>
    <joint armature="0.1"/>
    <geom contype="0" conaffinity="0" condim="1" density="1000"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
  </default>
  <worldbody>
    <light directional="true" pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="40 40 0.1" pos="0 0 -0.1" condim="3"/>
    <body name="torso" pos="0 0 0">
      <joint name="slider1" type="slide" axis="1 0 0" limited="false"/>
      <joint name="slider2" type="slide" axis="0 1 0" limited="false"/>
      <joint name="free_body_rot" type="hinge" axis="0 0 1" limited="false"/>
      <geom name="front" type="capsule" fromto="1.5 0 0 0.5 0 0" size="0.1"/>
      <body name="mid" pos="0.5 0 0">
        <joint name="motor1_rot" type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
        <geom name="mid" type="capsule" fromto="0 0 0 -1 0 0" size="0.1"/>
        <body name="back" pos="-1 0 0">
          <joint name="motor2_rot" type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
          <geom name="back" type="capsule" fromto="0 0 0 -1 0 0" size="0.1"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor1" joint="motor1_rot" gear="150"/>
    <motor name="motor2" joint="motor2_rot" gear="150"/>
  </actuator>
</mujoco>
