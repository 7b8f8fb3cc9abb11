<mujoco model="mug_stand">
  <!-- Towel / mug stand: weighted base 18 cm across, post 0.44 m, two arms (24 cm, tilted up 0.15 rad) towards +y at 0.38 m and -y at 0.32 m with end knobs. 1.06 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="mug_stand">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="mug_stand_base" rgba="0.25 0.25 0.28 1"/>
    <material name="mug_stand_wood" rgba="0.6 0.42 0.25 1"/>
  </asset>

  <worldbody>
    <body name="mug_stand" childclass="mug_stand">
      <geom name="mug_stand_base_visual" class="visual" type="cylinder" size="0.09 0.01" pos="0 0 0.01" material="mug_stand_base"/>
      <geom name="mug_stand_base" class="collision" type="cylinder" size="0.09 0.01" pos="0 0 0.01" mass="0.9"/>
      <geom name="mug_stand_post_visual" class="visual" type="cylinder" size="0.012" fromto="0 0 0.02 0 0 0.44" material="mug_stand_wood"/>
      <geom name="mug_stand_post" class="collision" type="cylinder" size="0.012" fromto="0 0 0.02 0 0 0.44" mass="0.12"/>
      <geom name="mug_stand_finial" class="visual" type="sphere" size="0.017" pos="0 0 0.445" material="mug_stand_wood"/>
      <geom name="mug_stand_arm0_visual" class="visual" type="capsule" size="0.012" fromto="0 0.01 0.38 0 0.2373 0.4159" material="mug_stand_wood"/>
      <geom name="mug_stand_arm0" class="collision" type="capsule" size="0.012" fromto="0 0.01 0.38 0 0.2373 0.4159" mass="0.03" friction="0.4 0.01 0.0001"/>
      <geom name="mug_stand_knob0_visual" class="visual" type="sphere" size="0.018" pos="0 0.2373 0.4159" material="mug_stand_wood"/>
      <geom name="mug_stand_knob0" class="collision" type="sphere" size="0.018" pos="0 0.2373 0.4159" mass="0.005"/>
      <site name="mug_stand_arm0_mid" type="sphere" pos="0 0.1285 0.3994" size="0.006" rgba="0.2 0.9 0.2 0.3" group="4"/>
      <geom name="mug_stand_arm1_visual" class="visual" type="capsule" size="0.012" fromto="0 -0.01 0.32 0 -0.2373 0.3559" material="mug_stand_wood"/>
      <geom name="mug_stand_arm1" class="collision" type="capsule" size="0.012" fromto="0 -0.01 0.32 0 -0.2373 0.3559" mass="0.03" friction="0.4 0.01 0.0001"/>
      <geom name="mug_stand_knob1_visual" class="visual" type="sphere" size="0.018" pos="0 -0.2373 0.3559" material="mug_stand_wood"/>
      <geom name="mug_stand_knob1" class="collision" type="sphere" size="0.018" pos="0 -0.2373 0.3559" mass="0.005"/>
      <site name="mug_stand_arm1_mid" type="sphere" pos="0 -0.1285 0.3394" size="0.006" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
