<mujoco model="hsr scene">
  <include file="hsr.xml"/>

  <statistic center="0.3 0 0.6" extent="1.6"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="150" elevation="-25" offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512"
             height="3072"/>
    <texture type="2d" name="floor_grid" builtin="checker" mark="edge" rgb1="0.72 0.66 0.58"
             rgb2="0.66 0.6 0.52" markrgb="0.6 0.55 0.48" width="300" height="300"/>
    <material name="floor_mat" texture="floor_grid" texuniform="true" texrepeat="4 4"
              reflectance="0"/>
  </asset>

  <worldbody>
    <light name="ceiling" pos="0 0 3" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5"/>
    <!-- The floor collides with props (contype 1) but not with the robot, whose base rides on
         planar joints above it. -->
    <geom name="floor" type="plane" size="0 0 0.05" material="floor_mat" contype="2"
          conaffinity="1"/>
  </worldbody>
</mujoco>
