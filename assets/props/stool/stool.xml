<mujoco model="stool">
  <!-- Low side table / stool, 0.4 x 0.4 m top at 0.4 m, four legs. Static. -->
  <compiler angle="radian"/>

  <default>
    <default class="stool">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="stool_top" rgba="0.35 0.42 0.55 1"/>
    <material name="stool_leg" rgba="0.25 0.27 0.3 1"/>
  </asset>

  <worldbody>
    <body name="stool" childclass="stool">
      <geom name="stool_top_visual" class="visual" type="box" size="0.2 0.2 0.015" pos="0 0 0.385" material="stool_top"/>
      <geom name="stool_top" class="collision" type="box" size="0.2 0.2 0.015" pos="0 0 0.385" mass="3"/>
      <geom name="stool_leg0_visual" class="visual" type="box" size="0.02 0.02 0.185" pos="0.17 0.17 0.185" material="stool_leg"/>
      <geom name="stool_leg0" class="collision" type="box" size="0.02 0.02 0.185" pos="0.17 0.17 0.185" mass="0.5"/>
      <geom name="stool_leg1_visual" class="visual" type="box" size="0.02 0.02 0.185" pos="0.17 -0.17 0.185" material="stool_leg"/>
      <geom name="stool_leg1" class="collision" type="box" size="0.02 0.02 0.185" pos="0.17 -0.17 0.185" mass="0.5"/>
      <geom name="stool_leg2_visual" class="visual" type="box" size="0.02 0.02 0.185" pos="-0.17 0.17 0.185" material="stool_leg"/>
      <geom name="stool_leg2" class="collision" type="box" size="0.02 0.02 0.185" pos="-0.17 0.17 0.185" mass="0.5"/>
      <geom name="stool_leg3_visual" class="visual" type="box" size="0.02 0.02 0.185" pos="-0.17 -0.17 0.185" material="stool_leg"/>
      <geom name="stool_leg3" class="collision" type="box" size="0.02 0.02 0.185" pos="-0.17 -0.17 0.185" mass="0.5"/>
      <site name="stool_surface" type="box" pos="0 0 0.4" size="0.2 0.2 0.001" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
