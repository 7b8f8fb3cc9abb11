<mujoco model="laptop">
  <!-- Laptop: base 0.23 deep x 0.33 wide x 0.02 m; the screen hinges at the back (+x) edge on laptop_hinge, 0 (closed) .. 2.0 rad; friction loss holds it at any angle. Static. -->
  <compiler angle="radian"/>

  <default>
    <default class="laptop">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="laptop_shell" rgba="0.72 0.74 0.78 1"/>
    <material name="laptop_keys" rgba="0.15 0.15 0.17 1"/>
    <material name="laptop_display" rgba="0.1 0.2 0.45 1" emission="0.3"/>
  </asset>

  <worldbody>
    <body name="laptop" childclass="laptop">
      <geom name="laptop_base_visual" class="visual" type="box" size="0.115 0.165 0.01" pos="0 0 0.01" material="laptop_shell"/>
      <geom name="laptop_base" class="collision" type="box" size="0.115 0.165 0.01" pos="0 0 0.01" mass="1.1"/>
      <geom name="laptop_keyboard" class="visual" type="box" size="0.05 0.14 0.0005" pos="0.035 0 0.0202" material="laptop_keys"/>
      <geom name="laptop_touchpad" class="visual" type="box" size="0.03 0.045 0.0005" pos="-0.07 0 0.0202" material="laptop_keys"/>
      <body name="laptop_screen" pos="0.115 0 0.02">
        <joint name="laptop_hinge" type="hinge" axis="0 1 0" range="0 2.0" damping="0.1" frictionloss="0.6" armature="0.001" solimpfriction="0.99 0.999 0.001"/>
        <geom name="laptop_screen_visual" class="visual" type="box" size="0.11 0.163 0.0035" pos="-0.11 0 0.0035" material="laptop_shell"/>
        <geom name="laptop_screen" class="collision" type="box" size="0.11 0.163 0.0035" pos="-0.11 0 0.0035" mass="0.4"/>
        <geom name="laptop_display" class="visual" type="box" size="0.1 0.15 0.0003" pos="-0.11 0 -0.0002" material="laptop_display"/>
        <site name="laptop_screen_edge" type="sphere" pos="-0.215 0 0.0035" size="0.006" rgba="0.2 0.9 0.2 0.3" group="4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
