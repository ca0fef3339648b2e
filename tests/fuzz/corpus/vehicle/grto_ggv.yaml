# TUM global_racetrajectory_optimization's vehicle (params/racecar.ini + inputs/veh_dyn_info, commit a9995e2,
# LGPL-3.0), as trajectory_planning_helpers' point-mass "ggv" model: ax_avail = ax_max(v) (1 - (|ay|/ay_max(v))^k)^(1/k),
# acceleration also capped by ax_max_machines(v), drag a = drag_coeff v^2 / mass outside the tyre limits, v <= v_max.
# Numbers only (no code) taken from ../shared/data/peer-results/grto-berlin-2018/grto_vehicle.csv.
name: grto_racecar
kind: ggv
gravity: 9.81
v_max: 70.0              # m/s
ggv:
  mass: 1200.0           # kg
  drag_coeff: 0.75       # kg/m (0.5 rho c_w A)
  exponent: 1.0          # dyn_model_exp: 1 = diamond
  v:      [0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 56, 60, 66, 72]
  ax_max: [12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12]
  ay_max: [12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12]
  machines_v:      [0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 56, 60, 66, 72]
  machines_ax_max: [5.3, 5.3, 5.3, 5.3, 5.3, 5.3, 5.3, 5.3, 5.3, 5.3, 5.1, 5.0, 4.6, 4.1, 3.7, 2.7, 2.2, 1.5]
body:
  length: 4.7
  width: 2.0
  height: 1.2
  safety_margin: 0.7     # 1.7 m per side = half of the 3.4 m optimisation width
