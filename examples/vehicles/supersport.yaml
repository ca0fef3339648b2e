# The Supersport motorcycle of Biniewicz & Pyrz 2024 (docs/model.md §6 Table 1, §4.1 Table 2, §3.4 torque curve).
# Units: SI (kg, m, m^2, kg/m^3, N m, rpm, 1/s^2). Keys are documented in docs/vehicle-file.md.
name: supersport
kind: motorcycle
gravity: 9.81            # m/s^2
chassis:
  mass: 255              # kg, bike + rider
  wheelbase: 1.40        # m, w
  cog_rear: 0.69         # m, b: CoG distance from the rear contact point
  cog_height: 0.66       # m, h
  cop_height: 0.66       # m, h_p: centre of pressure height
aero:
  drag_area: 0.28        # m^2, C_d A
  air_density: 1.20      # kg/m^3
tyres:
  mu_x: 1.18             # longitudinal friction coefficient
  mu_y: 1.13             # lateral friction coefficient
  rolling_coeff: 0.02    # f_w, rolling resistance on the actual load
engine:
  # docs/model.md §3.4 placeholder curve, interpolated linearly; the last point is the limiter
  torque_rpm: [4000, 6000, 7000, 8000, 9000, 10000, 11000, 12000, 13000, 14000, 15000, 16000]
  torque_nm:  [30, 42, 45, 48, 52, 56, 58, 58, 56, 53, 48, 40]
  torque_scale: 1.0
  efficiency: 1.0        # eta_t: torque measured at the rear wheel
transmission:
  primary_ratio: 2.07    # i_p
  gear_ratios: [2.00, 1.67, 1.44, 1.29, 1.15]   # gears 2..6 (gear 1 excluded, as [BP24])
  first_gear: 2
  final_ratio: 2.88      # i_s
  wheel_radius: 0.330    # m, r_t
jerk:                    # J(V) = beta0 / V + beta1 in 1/s^2 (per metre of s), docs/model.md §4
  beta0_xa: 15.440
  beta1_xa: -0.148
  beta0_xd: -28.440
  beta1_xd: 0.148
  beta0_y: 32.559
  beta1_y: -0.378
  v_min: 5.0             # m/s, limits evaluated at max(V, v_min)
  floor: 0.02            # 1/s^2, |J| floor
envelope:
  brake_exponent: 2.0    # p of the semi-empirical braking ellipse
  contact_min_g: 0.05    # g~ below this (in g) is airborne
body:                    # for the boundary check and the default margin
  length: 2.05           # m
  width: 0.75            # m
  height: 1.15           # m
  safety_margin: 0.5     # m, added to half the width
