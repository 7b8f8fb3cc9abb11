<mujoco model="cardboard_box">
  <!-- Open-top cardboard box 0.3 x 0.25 x 0.2 m with a lid hinged at the back (+x) top edge, cardboard_box_lid_hinge 0 (closed) .. 2.2 rad; its friction loss (0.25 N m, above the lid's ~0.13 N m gravity torque) holds the lid at any angle. -->
  <compiler angle="radian"/>

  <default>
    <default class="cardboard_box">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="cardboard_box_card" rgba="0.76 0.6 0.4 1"/>
    <material name="cardboard_box_lid" rgba="0.7 0.55 0.36 1"/>
    <material name="cardboard_box_tape" rgba="0.9 0.85 0.7 1"/>
  </asset>

  <worldbody>
    <body name="cardboard_box" childclass="cardboard_box">
      <geom name="cardboard_box_bottom_visual" class="visual" type="box" size="0.15 0.125 0.0025" pos="0 0 0.0025" material="cardboard_box_card"/>
      <geom name="cardboard_box_bottom" class="collision" type="box" size="0.15 0.125 0.0025" pos="0 0 0.0025" mass="0.08"/>
      <geom name="cardboard_box_wall_x0_visual" class="visual" type="box" size="0.0025 0.125 0.1" pos="-0.1475 0 0.1" material="cardboard_box_card"/>
      <geom name="cardboard_box_wall_x0" class="collision" type="box" size="0.0025 0.125 0.1" pos="-0.1475 0 0.1" mass="0.06"/>
      <geom name="cardboard_box_wall_x1_visual" class="visual" type="box" size="0.0025 0.125 0.1" pos="0.1475 0 0.1" material="cardboard_box_card"/>
      <geom name="cardboard_box_wall_x1" class="collision" type="box" size="0.0025 0.125 0.1" pos="0.1475 0 0.1" mass="0.06"/>
      <geom name="cardboard_box_wall_y0_visual" class="visual" type="box" size="0.145 0.0025 0.1" pos="0 -0.1225 0.1" material="cardboard_box_card"/>
      <geom name="cardboard_box_wall_y0" class="collision" type="box" size="0.145 0.0025 0.1" pos="0 -0.1225 0.1" mass="0.05"/>
      <geom name="cardboard_box_wall_y1_visual" class="visual" type="box" size="0.145 0.0025 0.1" pos="0 0.1225 0.1" material="cardboard_box_card"/>
      <geom name="cardboard_box_wall_y1" class="collision" type="box" size="0.145 0.0025 0.1" pos="0 0.1225 0.1" mass="0.05"/>
      <geom name="cardboard_box_tape" class="visual" type="box" size="0.002 0.03 0.04" pos="-0.151 0 0.16" material="cardboard_box_tape"/>
      <site name="cardboard_box_interior" type="box" pos="0 0 0.1025" size="0.143 0.118 0.0955" rgba="0.2 0.9 0.2 0.3" group="4"/>
      <body name="cardboard_box_lid" pos="0.15 0 0.2">
        <joint name="cardboard_box_lid_hinge" type="hinge" axis="0 1 0" range="0 2.2" damping="0.02" frictionloss="0.25" armature="0.001" solimpfriction="0.99 0.999 0.001"/>
        <geom name="cardboard_box_lid_visual" class="visual" type="box" size="0.15 0.125 0.0025" pos="-0.15 0 0.0025" material="cardboard_box_lid"/>
        <geom name="cardboard_box_lid" class="collision" type="box" size="0.15 0.125 0.0025" pos="-0.15 0 0.0025" mass="0.06"/>
        <geom name="cardboard_box_lid_flap_visual" class="visual" type="box" size="0.0025 0.115 0.015" pos="-0.3025 0 -0.01" material="cardboard_box_lid"/>
        <geom name="cardboard_box_lid_flap" class="collision" type="box" size="0.0025 0.115 0.015" pos="-0.3025 0 -0.01" mass="0.01"/>
        <site name="cardboard_box_lid_edge" type="sphere" pos="-0.28 0 0.005" size="0.008" rgba="0.2 0.9 0.2 0.3" group="4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
