<mujoco model="banana">
  <!-- Banana, ~19 cm along a curved arc in the x-y plane, 3.4 cm thick, 0.12 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="banana">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="6" friction="1 0.01 0.001"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="banana_peel" rgba="0.98 0.85 0.2 1"/>
    <material name="banana_stalk" rgba="0.4 0.35 0.1 1"/>
  </asset>

  <worldbody>
    <body name="banana" childclass="banana">
      <geom name="banana_seg0_visual" class="visual" type="capsule" size="0.0136" fromto="-0.075 -0.0156 0.017 -0.0478 0.0029 0.017" material="banana_peel"/>
      <geom name="banana_seg0" class="collision" type="capsule" size="0.0136" fromto="-0.075 -0.0156 0.017 -0.0478 0.0029 0.017" mass="0.024"/>
      <geom name="banana_seg1_visual" class="visual" type="capsule" size="0.017" fromto="-0.0478 0.0029 0.017 -0.0164 0.0127 0.017" material="banana_peel"/>
      <geom name="banana_seg1" class="collision" type="capsule" size="0.017" fromto="-0.0478 0.0029 0.017 -0.0164 0.0127 0.017" mass="0.024"/>
      <geom name="banana_seg2_visual" class="visual" type="capsule" size="0.017" fromto="-0.0164 0.0127 0.017 0.0164 0.0127 0.017" material="banana_peel"/>
      <geom name="banana_seg2" class="collision" type="capsule" size="0.017" fromto="-0.0164 0.0127 0.017 0.0164 0.0127 0.017" mass="0.024"/>
      <geom name="banana_seg3_visual" class="visual" type="capsule" size="0.017" fromto="0.0164 0.0127 0.017 0.0478 0.0029 0.017" material="banana_peel"/>
      <geom name="banana_seg3" class="collision" type="capsule" size="0.017" fromto="0.0164 0.0127 0.017 0.0478 0.0029 0.017" mass="0.024"/>
      <geom name="banana_seg4_visual" class="visual" type="capsule" size="0.0136" fromto="0.0478 0.0029 0.017 0.075 -0.0156 0.017" material="banana_peel"/>
      <geom name="banana_seg4" class="collision" type="capsule" size="0.0136" fromto="0.0478 0.0029 0.017 0.075 -0.0156 0.017" mass="0.024"/>
      <geom name="banana_stalk" class="visual" type="capsule" size="0.006" fromto="0.075 -0.0156 0.017 0.087 -0.0256 0.021" material="banana_stalk"/>
    </body>
  </worldbody>
</mujoco>
