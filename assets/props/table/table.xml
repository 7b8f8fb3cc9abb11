<mujoco model="table">
  <!-- Dining table, 1.2 x 0.8 m top at 0.75 m, four legs. Static. -->
  <compiler angle="radian"/>

  <default>
    <default class="table">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="table_wood" rgba="0.72 0.53 0.34 1"/>
    <material name="table_leg" rgba="0.45 0.3 0.18 1"/>
  </asset>

  <worldbody>
    <body name="table" childclass="table">
      <geom name="table_top_visual" class="visual" type="box" size="0.6 0.4 0.015" pos="0 0 0.735" material="table_wood"/>
      <geom name="table_top" class="collision" type="box" size="0.6 0.4 0.015" pos="0 0 0.735" mass="14"/>
      <geom name="table_leg0_visual" class="visual" type="box" size="0.03 0.03 0.36" pos="0.55 0.35 0.36" material="table_leg"/>
      <geom name="table_leg0" class="collision" type="box" size="0.03 0.03 0.36" pos="0.55 0.35 0.36" mass="1.5"/>
      <geom name="table_leg1_visual" class="visual" type="box" size="0.03 0.03 0.36" pos="0.55 -0.35 0.36" material="table_leg"/>
      <geom name="table_leg1" class="collision" type="box" size="0.03 0.03 0.36" pos="0.55 -0.35 0.36" mass="1.5"/>
      <geom name="table_leg2_visual" class="visual" type="box" size="0.03 0.03 0.36" pos="-0.55 0.35 0.36" material="table_leg"/>
      <geom name="table_leg2" class="collision" type="box" size="0.03 0.03 0.36" pos="-0.55 0.35 0.36" mass="1.5"/>
      <geom name="table_leg3_visual" class="visual" type="box" size="0.03 0.03 0.36" pos="-0.55 -0.35 0.36" material="table_leg"/>
      <geom name="table_leg3" class="collision" type="box" size="0.03 0.03 0.36" pos="-0.55 -0.35 0.36" mass="1.5"/>
      <site name="table_surface" type="box" pos="0 0 0.75" size="0.6 0.4 0.001" rgba="0.2 0.9 0.2 0.3" group="4"/>
      <site name="table_under" type="box" pos="0 0 0.36" size="0.52 0.32 0.36" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
