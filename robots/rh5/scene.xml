<!-- RH5 on a flat floor. Shadows are off (shadowsize 0): on the CPU renderer they
     cost 5-10x in frame rate (a trivial scene at 224 px: 27 frames/s with the default
     shadows, 340 without, measured when the project was set up). Multisample anti-aliasing is off too
     (offsamples 0): at 224 x 224 on Mesa llvmpipe it cut the ego camera from 116 to 43
     frames/s (benchmarks/render_speed.py). -->
<mujoco model="rh5 scene">
  <include file="rh5.xml"/>

  <statistic center="0 0 0.9" extent="2.0"/>

  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.35 0.35 0.35" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="140" elevation="-20" offwidth="640" offheight="480"/>
    <map znear="0.01"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.55 0.7 0.85" rgb2="0.9 0.92 0.95" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.62 0.6 0.56"
             rgb2="0.54 0.52 0.48" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="2 2" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 6" dir="0 0.3 -1" directional="true" castshadow="false"/>
    <light name="spotlight" mode="targetbodycom" target="RH5_Root_Link" pos="0 -4 6" cutoff="60"
           castshadow="false"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="1" conaffinity="1"
          condim="3" friction="1 0.005 0.0001"/>
  </worldbody>
</mujoco>
