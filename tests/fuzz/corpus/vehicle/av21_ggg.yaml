# TUM's Dallara AV-21 g-g-g table (TUMRT/sampling_based_3D_local_planning, GPL-3.0), read from ../shared
# (not copied): the diamond form in the velocity frame with gg_margin 0.1, as their published racing lines.
name: dallara_av21
kind: gg_table
v_max: 90.0              # m/s
table:
  path: ../../../shared/data/tumrt-sampling-3d/gg_diagrams/dallaraAV21/velocity_frame
  form: diamond
  margin: 0.1
body:
  length: 4.9
  width: 1.93
  height: 1.1
  safety_margin: 0.5     # 1.465 m from each edge
