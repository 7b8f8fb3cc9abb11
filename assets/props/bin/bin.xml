<mujoco model="bin">
  <!-- Open plastic tub 0.36 x 0.28 x 0.22 m (receptacle for bin picking). Static. -->
  <compiler angle="radian"/>

  <default>
    <default class="bin">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="bin_plastic" rgba="0.3 0.65 0.45 1"/>
    <material name="bin_rim" rgba="0.2 0.5 0.35 1"/>
  </asset>

  <worldbody>
    <body name="bin" childclass="bin">
      <geom name="bin_bottom_visual" class="visual" type="box" size="0.18 0.14 0.004" pos="0 0 0.004" material="bin_plastic"/>
      <geom name="bin_bottom" class="collision" type="box" size="0.18 0.14 0.004" pos="0 0 0.004" mass="0.2"/>
      <geom name="bin_wall_x0_visual" class="visual" type="box" size="0.004 0.14 0.11" pos="-0.176 0 0.11" material="bin_plastic"/>
      <geom name="bin_wall_x0" class="collision" type="box" size="0.004 0.14 0.11" pos="-0.176 0 0.11" mass="0.12"/>
      <geom name="bin_wall_x1_visual" class="visual" type="box" size="0.004 0.14 0.11" pos="0.176 0 0.11" material="bin_plastic"/>
      <geom name="bin_wall_x1" class="collision" type="box" size="0.004 0.14 0.11" pos="0.176 0 0.11" mass="0.12"/>
      <geom name="bin_wall_y0_visual" class="visual" type="box" size="0.172 0.004 0.11" pos="0 -0.136 0.11" material="bin_plastic"/>
      <geom name="bin_wall_y0" class="collision" type="box" size="0.172 0.004 0.11" pos="0 -0.136 0.11" mass="0.15"/>
      <geom name="bin_wall_y1_visual" class="visual" type="box" size="0.172 0.004 0.11" pos="0 0.136 0.11" material="bin_plastic"/>
      <geom name="bin_wall_y1" class="collision" type="box" size="0.172 0.004 0.11" pos="0 0.136 0.11" mass="0.15"/>
      <geom name="bin_rim_x0" class="visual" type="box" size="0.008 0.146 0.006" pos="-0.178 0 0.216" material="bin_rim"/>
      <geom name="bin_rim_x1" class="visual" type="box" size="0.008 0.146 0.006" pos="0.178 0 0.216" material="bin_rim"/>
      <site name="bin_interior" type="box" pos="0 0 0.114" size="0.17 0.13 0.104" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
