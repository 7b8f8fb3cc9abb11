<mujoco model="shelf">
  <!-- Wooden shelf 0.4 deep x 0.34 wide x 0.9 high; the bottom slot holds a sliding open-top storage bin (0.35 x 0.25 x 0.2) on the slide joint shelf_storage_bin_slide. Static. -->
  <compiler angle="radian"/>

  <default>
    <default class="shelf">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="shelf_wood" rgba="0.85 0.78 0.66 1"/>
    <material name="shelf_bin" rgba="0.25 0.55 0.85 1"/>
    <material name="shelf_bin_handle" rgba="0.15 0.4 0.7 1"/>
  </asset>

  <worldbody>
    <body name="shelf" childclass="shelf">
      <geom name="shelf_side0_visual" class="visual" type="box" size="0.2 0.009 0.45" pos="0 0.161 0.45" material="shelf_wood"/>
      <geom name="shelf_side0" class="collision" type="box" size="0.2 0.009 0.45" pos="0 0.161 0.45" mass="3"/>
      <geom name="shelf_side1_visual" class="visual" type="box" size="0.2 0.009 0.45" pos="0 -0.161 0.45" material="shelf_wood"/>
      <geom name="shelf_side1" class="collision" type="box" size="0.2 0.009 0.45" pos="0 -0.161 0.45" mass="3"/>
      <geom name="shelf_back_visual" class="visual" type="box" size="0.003 0.152 0.45" pos="0.197 0 0.45" material="shelf_wood"/>
      <geom name="shelf_back" class="collision" type="box" size="0.003 0.152 0.45" pos="0.197 0 0.45" mass="2"/>
      <geom name="shelf_board0_visual" class="visual" type="box" size="0.2 0.152 0.009" pos="0 0 0.05" material="shelf_wood"/>
      <geom name="shelf_board0" class="collision" type="box" size="0.2 0.152 0.009" pos="0 0 0.05" mass="1.5"/>
      <geom name="shelf_board1_visual" class="visual" type="box" size="0.2 0.152 0.009" pos="0 0 0.33" material="shelf_wood"/>
      <geom name="shelf_board1" class="collision" type="box" size="0.2 0.152 0.009" pos="0 0 0.33" mass="1.5"/>
      <geom name="shelf_board2_visual" class="visual" type="box" size="0.2 0.152 0.009" pos="0 0 0.61" material="shelf_wood"/>
      <geom name="shelf_board2" class="collision" type="box" size="0.2 0.152 0.009" pos="0 0 0.61" mass="1.5"/>
      <geom name="shelf_board3_visual" class="visual" type="box" size="0.2 0.152 0.009" pos="0 0 0.891" material="shelf_wood"/>
      <geom name="shelf_board3" class="collision" type="box" size="0.2 0.152 0.009" pos="0 0 0.891" mass="1.5"/>
      <geom name="shelf_plinth_visual" class="visual" type="box" size="0.005 0.152 0.0205" pos="-0.185 0 0.0205" material="shelf_wood"/>
      <geom name="shelf_plinth" class="collision" type="box" size="0.005 0.152 0.0205" pos="-0.185 0 0.0205" mass="0.5"/>
      <body name="shelf_storage_bin" pos="-0.013 0 0.06">
        <joint name="shelf_storage_bin_slide" type="slide" axis="-1 0 0" range="0 0.28" damping="4" frictionloss="0.5" armature="0.01" solimpfriction="0.99 0.999 0.001"/>
        <geom name="shelf_storage_bin_bottom_visual" class="visual" type="box" size="0.175 0.125 0.003" pos="0 0 0.003" material="shelf_bin"/>
        <geom name="shelf_storage_bin_bottom" class="collision" type="box" size="0.175 0.125 0.003" pos="0 0 0.003" mass="0.15"/>
        <geom name="shelf_storage_bin_wall_x0_visual" class="visual" type="box" size="0.003 0.125 0.1" pos="-0.172 0 0.1" material="shelf_bin"/>
        <geom name="shelf_storage_bin_wall_x0" class="collision" type="box" size="0.003 0.125 0.1" pos="-0.172 0 0.1" mass="0.08"/>
        <geom name="shelf_storage_bin_wall_x1_visual" class="visual" type="box" size="0.003 0.125 0.1" pos="0.172 0 0.1" material="shelf_bin"/>
        <geom name="shelf_storage_bin_wall_x1" class="collision" type="box" size="0.003 0.125 0.1" pos="0.172 0 0.1" mass="0.08"/>
        <geom name="shelf_storage_bin_wall_y0_visual" class="visual" type="box" size="0.169 0.003 0.1" pos="0 -0.122 0.1" material="shelf_bin"/>
        <geom name="shelf_storage_bin_wall_y0" class="collision" type="box" size="0.169 0.003 0.1" pos="0 -0.122 0.1" mass="0.1"/>
        <geom name="shelf_storage_bin_wall_y1_visual" class="visual" type="box" size="0.169 0.003 0.1" pos="0 0.122 0.1" material="shelf_bin"/>
        <geom name="shelf_storage_bin_wall_y1" class="collision" type="box" size="0.169 0.003 0.1" pos="0 0.122 0.1" mass="0.1"/>
        <geom name="shelf_storage_bin_handle_visual" class="visual" type="box" size="0.012 0.06 0.006" pos="-0.187 0 0.18" material="shelf_bin_handle"/>
        <geom name="shelf_storage_bin_handle" class="collision" type="box" size="0.012 0.06 0.006" pos="-0.187 0 0.18" mass="0.02"/>
        <site name="shelf_storage_bin_interior" type="box" pos="0 0 0.103" size="0.167 0.117 0.095" rgba="0.2 0.9 0.2 0.3" group="4"/>
        <site name="shelf_storage_bin_front" type="sphere" pos="-0.199 0 0.18" size="0.01" rgba="0.2 0.9 0.2 0.3" group="4"/>
      </body>
      <site name="shelf_slot" type="box" pos="0.012 0 0.18" size="0.188 0.152 0.12" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
