<mujoco model="tabletop_drawer">
  <!-- Small chest of two drawers (0.3 deep x 0.35 wide x 0.2 high) for a table top; the top drawer slides out on tabletop_drawer_slide (0..0.2 m) and has a small 8 x 1.5 cm handle sticking 2.5 cm out of the front (-x). Static. -->
  <compiler angle="radian"/>

  <default>
    <default class="tabletop_drawer">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="tabletop_drawer_body" rgba="0.93 0.9 0.84 1"/>
    <material name="tabletop_drawer_front" rgba="0.55 0.7 0.6 1"/>
    <material name="tabletop_drawer_handle" rgba="0.25 0.25 0.28 1"/>
    <material name="tabletop_drawer_tray" rgba="0.82 0.78 0.7 1"/>
  </asset>

  <worldbody>
    <body name="tabletop_drawer" childclass="tabletop_drawer">
      <geom name="tabletop_drawer_bottom_visual" class="visual" type="box" size="0.15 0.175 0.005" pos="0 0 0.005" material="tabletop_drawer_body"/>
      <geom name="tabletop_drawer_bottom" class="collision" type="box" size="0.15 0.175 0.005" pos="0 0 0.005" mass="0.4"/>
      <geom name="tabletop_drawer_top_visual" class="visual" type="box" size="0.15 0.175 0.005" pos="0 0 0.195" material="tabletop_drawer_body"/>
      <geom name="tabletop_drawer_top" class="collision" type="box" size="0.15 0.175 0.005" pos="0 0 0.195" mass="0.4"/>
      <geom name="tabletop_drawer_divider_visual" class="visual" type="box" size="0.15 0.165 0.005" pos="0 0 0.1" material="tabletop_drawer_body"/>
      <geom name="tabletop_drawer_divider" class="collision" type="box" size="0.15 0.165 0.005" pos="0 0 0.1" mass="0.3"/>
      <geom name="tabletop_drawer_side0_visual" class="visual" type="box" size="0.15 0.005 0.09" pos="0 0.17 0.1" material="tabletop_drawer_body"/>
      <geom name="tabletop_drawer_side0" class="collision" type="box" size="0.15 0.005 0.09" pos="0 0.17 0.1" mass="0.3"/>
      <geom name="tabletop_drawer_side1_visual" class="visual" type="box" size="0.15 0.005 0.09" pos="0 -0.17 0.1" material="tabletop_drawer_body"/>
      <geom name="tabletop_drawer_side1" class="collision" type="box" size="0.15 0.005 0.09" pos="0 -0.17 0.1" mass="0.3"/>
      <geom name="tabletop_drawer_back_visual" class="visual" type="box" size="0.005 0.165 0.09" pos="0.145 0 0.1" material="tabletop_drawer_body"/>
      <geom name="tabletop_drawer_back" class="collision" type="box" size="0.005 0.165 0.09" pos="0.145 0 0.1" mass="0.3"/>
      <geom name="tabletop_drawer_lower_front_visual" class="visual" type="box" size="0.006 0.171 0.04" pos="-0.156 0 0.052" material="tabletop_drawer_front"/>
      <geom name="tabletop_drawer_lower_front" class="collision" type="box" size="0.006 0.171 0.04" pos="-0.156 0 0.052" mass="0.1"/>
      <geom name="tabletop_drawer_lower_handle_visual" class="visual" type="box" size="0.0125 0.04 0.0075" pos="-0.1745 0 0.052" material="tabletop_drawer_handle"/>
      <geom name="tabletop_drawer_lower_handle" class="collision" type="box" size="0.0125 0.04 0.0075" pos="-0.1745 0 0.052" mass="0.01"/>
      <body name="tabletop_drawer_drawer">
        <joint name="tabletop_drawer_slide" type="slide" axis="-1 0 0" range="0 0.2" damping="3" frictionloss="0.3" armature="0.01" solimpfriction="0.99 0.999 0.001"/>
        <geom name="tabletop_drawer_front_visual" class="visual" type="box" size="0.006 0.171 0.04" pos="-0.156 0 0.1475" material="tabletop_drawer_front"/>
        <geom name="tabletop_drawer_front" class="collision" type="box" size="0.006 0.171 0.04" pos="-0.156 0 0.1475" mass="0.1"/>
        <geom name="tabletop_drawer_handle_visual" class="visual" type="box" size="0.0125 0.04 0.0075" pos="-0.1745 0 0.1475" material="tabletop_drawer_handle"/>
        <geom name="tabletop_drawer_handle" class="collision" type="box" size="0.0125 0.04 0.0075" pos="-0.1745 0 0.1475" mass="0.02" friction="1.2 0.01 0.0001"/>
        <geom name="tabletop_drawer_tray_bottom_visual" class="visual" type="box" size="0.132 0.155 0.003" pos="-0.006 0 0.113" material="tabletop_drawer_tray"/>
        <geom name="tabletop_drawer_tray_bottom" class="collision" type="box" size="0.132 0.155 0.003" pos="-0.006 0 0.113" mass="0.05"/>
        <geom name="tabletop_drawer_tray_side0_visual" class="visual" type="box" size="0.132 0.003 0.03" pos="-0.006 0.152 0.14" material="tabletop_drawer_tray"/>
        <geom name="tabletop_drawer_tray_side0" class="collision" type="box" size="0.132 0.003 0.03" pos="-0.006 0.152 0.14" mass="0.03"/>
        <geom name="tabletop_drawer_tray_side1_visual" class="visual" type="box" size="0.132 0.003 0.03" pos="-0.006 -0.152 0.14" material="tabletop_drawer_tray"/>
        <geom name="tabletop_drawer_tray_side1" class="collision" type="box" size="0.132 0.003 0.03" pos="-0.006 -0.152 0.14" mass="0.03"/>
        <geom name="tabletop_drawer_tray_back_visual" class="visual" type="box" size="0.003 0.149 0.03" pos="0.123 0 0.14" material="tabletop_drawer_tray"/>
        <geom name="tabletop_drawer_tray_back" class="collision" type="box" size="0.003 0.149 0.03" pos="0.123 0 0.14" mass="0.03"/>
        <site name="tabletop_drawer_handle_site" type="sphere" pos="-0.1745 0 0.1475" size="0.006" rgba="0.9 0.2 0.2 0.6" group="4"/>
        <site name="tabletop_drawer_interior" type="box" pos="-0.006 0 0.143" size="0.125 0.145 0.025" rgba="0.2 0.9 0.2 0.3" group="4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
