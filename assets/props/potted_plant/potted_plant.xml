<mujoco model="potted_plant">
  <!-- Potted plant: terracotta pot 17 cm across x 15 cm, soil top at 0.156 m (site potted_plant_soil), leaves up to ~0.36 m (visual only). 1.2 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="potted_plant">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="potted_plant_pot" rgba="0.78 0.42 0.28 1"/>
    <material name="potted_plant_soil" rgba="0.28 0.18 0.1 1"/>
    <material name="potted_plant_stem" rgba="0.3 0.5 0.2 1"/>
    <material name="potted_plant_leaf" rgba="0.2 0.6 0.25 1"/>
  </asset>

  <worldbody>
    <body name="potted_plant" childclass="potted_plant">
      <geom name="potted_plant_pot_visual" class="visual" type="cylinder" size="0.085 0.075" pos="0 0 0.075" material="potted_plant_pot"/>
      <geom name="potted_plant_pot" class="collision" type="cylinder" size="0.085 0.075" pos="0 0 0.075" mass="1.2"/>
      <geom name="potted_plant_rim" class="visual" type="cylinder" size="0.092 0.01" pos="0 0 0.145" material="potted_plant_pot"/>
      <geom name="potted_plant_soil_disk" class="visual" type="cylinder" size="0.08 0.004" pos="0 0 0.152" material="potted_plant_soil"/>
      <geom name="potted_plant_stem0" class="visual" type="capsule" size="0.003" fromto="0.01 0 0.155 0.1353 0 0.2545" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf0" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="0.104 0 0.2296" quat="0.9004 0 0.435 0" material="potted_plant_leaf"/>
      <geom name="potted_plant_stem1" class="visual" type="capsule" size="0.003" fromto="-0.005 0.0086 0.155 -0.0558 0.0953 0.2525" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf1" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="-0.0431 0.0737 0.2282" quat="0.4583 -0.3378 0.1938 0.7989" material="potted_plant_leaf"/>
      <geom name="potted_plant_stem2" class="visual" type="capsule" size="0.003" fromto="-0.0049 -0.0087 0.155 -0.0602 -0.1069 0.254" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf2" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="-0.0463 -0.0824 0.2292" quat="-0.4599 -0.3559 -0.2082 0.7864" material="potted_plant_leaf"/>
      <geom name="potted_plant_stem3" class="visual" type="capsule" size="0.003" fromto="0.0054 0.0084 0.155 0.0475 0.074 0.3392" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf3" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="0.037 0.0576 0.2932" quat="0.8601 -0.0952 0.1743 0.4699" material="potted_plant_leaf"/>
      <geom name="potted_plant_stem4" class="visual" type="capsule" size="0.003" fromto="-0.01 0.0004 0.155 -0.101 0.0042 0.3217" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf4" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="-0.0783 0.0033 0.2801" quat="0.0201 -0.2474 0.0051 0.9687" material="potted_plant_leaf"/>
      <geom name="potted_plant_stem5" class="visual" type="capsule" size="0.003" fromto="0.0047 -0.0088 0.155 0.0454 -0.0857 0.3351" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf5" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="0.0353 -0.0665 0.2901" quat="-0.8353 -0.115 -0.1912 0.5025" material="potted_plant_leaf"/>
      <geom name="potted_plant_stem6" class="visual" type="capsule" size="0.003" fromto="0.0088 0.0048 0.155 0.0281 0.0153 0.3739" material="potted_plant_stem"/>
      <geom name="potted_plant_leaf6" class="visual" type="ellipsoid" size="0.03 0.006 0.05" pos="0.0232 0.0127 0.3192" quat="0.9677 -0.0124 0.0484 0.2471" material="potted_plant_leaf"/>
      <site name="potted_plant_soil" type="cylinder" pos="0 0 0.156" size="0.08 0.002" rgba="0.4 0.25 0.1 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
