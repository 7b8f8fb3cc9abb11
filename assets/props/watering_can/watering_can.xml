<mujoco model="watering_can">
  <!-- Watering can, body 14 cm across x 16 cm, flat bail handle across the top along y (fingers close along x), spout towards +x ending at site watering_can_spout_tip. 0.39 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="watering_can">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="watering_can_metal" rgba="0.3 0.6 0.75 1"/>
    <material name="watering_can_dark" rgba="0.2 0.35 0.45 1"/>
  </asset>

  <worldbody>
    <body name="watering_can" childclass="watering_can">
      <geom name="watering_can_body_visual" class="visual" type="cylinder" size="0.07 0.08" pos="0 0 0.08" material="watering_can_metal"/>
      <geom name="watering_can_body" class="collision" type="cylinder" size="0.07 0.08" pos="0 0 0.08" mass="0.3"/>
      <geom name="watering_can_lid" class="visual" type="cylinder" size="0.05 0.003" pos="0 0 0.161" material="watering_can_dark"/>
      <!-- Flat bail handle across the top (along y, 1.4 cm thick along x): fingers closing
           along x press its flat faces, so the can can be tilted spout-down (about y) without
           turning in the grasp. -->
      <geom name="watering_can_handle_post0_visual" class="visual" type="box" size="0.007 0.006 0.035" pos="0 0.05 0.195" material="watering_can_dark"/>
      <geom name="watering_can_handle_post0" class="collision" type="box" size="0.007 0.006 0.035" pos="0 0.05 0.195" mass="0.01"/>
      <geom name="watering_can_handle_post1_visual" class="visual" type="box" size="0.007 0.006 0.035" pos="0 -0.05 0.195" material="watering_can_dark"/>
      <geom name="watering_can_handle_post1" class="collision" type="box" size="0.007 0.006 0.035" pos="0 -0.05 0.195" mass="0.01"/>
      <geom name="watering_can_handle_visual" class="visual" type="box" size="0.007 0.056 0.02" pos="0 0 0.23" material="watering_can_dark"/>
      <geom name="watering_can_handle" class="collision" type="box" size="0.007 0.056 0.02" pos="0 0 0.23" mass="0.03" friction="1.2 0.01 0.0001"/>
      <geom name="watering_can_spout_visual" class="visual" type="capsule" size="0.009" fromto="0.06 0 0.03 0.19 0 0.16" material="watering_can_metal"/>
      <geom name="watering_can_spout" class="collision" type="capsule" size="0.009" fromto="0.06 0 0.03 0.19 0 0.16" mass="0.04"/>
      <geom name="watering_can_rose" class="visual" type="cylinder" size="0.016 0.006" pos="0.195 0 0.165" quat="0.9239 0 0.3827 0" material="watering_can_dark"/>
      <site name="watering_can_spout_tip" type="sphere" pos="0.2 0 0.17" size="0.006" rgba="0.2 0.4 1 0.8" group="4"/>
      <site name="watering_can_grasp" type="sphere" pos="0 0 0.23" size="0.006" rgba="0.9 0.2 0.2 0.6" group="4"/>
    </body>
  </worldbody>
</mujoco>
