# Deep-sea Warrior HOV, 4-DOF model of the paper (section 4, eq. 26), read as NOTES item 5 says.
# Hydrodynamic coefficients are the paper's non-dimensional values x 10^3 ("primed"):
#   SI = value * 1e-3 * (water_density / 2) * length^p, p as listed in common/vehicle/hydrodynamics.cpp.
name: deep_sea_warrior
mass: 20000.0          # kg, in air (neutrally buoyant)
length: 9.3            # m
width: 3.0             # m
height: 4.0            # m
water_density: 1025.0  # kg/m^3
yaw_inertia: 0.0       # kg m^2; 0 = uniform box m (L^2 + W^2) / 12 = 1.59e5
added_mass:            # acceleration derivatives
  X_udot: -21.12
  Y_vdot: -132.206
  Y_rdot: 1.827
  Z_wdot: -116.125
  N_vdot: 1.827
  N_rdot: -4.916
damping:               # velocity derivatives (the monomial each multiplies)
  X_uu: -31.17         # u|u|
  X_vv: 3.44           # v^2
  X_ww: 27.39          # w^2
  X_uw: 8.06           # u w
  X_vr: 13.56          # v r
  X_rr: 9.267          # r^2
  Y_v: -251.81         # |u| v
  Y_r: 1.827           # |u| r
  Y_vv: -306.12        # v|v|
  Y_vr: -137.78        # v|r|
  Y_rr: 1.25           # r|r|
  Y_vw: 263.41         # v w
  Z_w: -101.67         # |u| w
  Z_absw: 37.25        # u|w|
  Z_ww: -337.0         # w|w|
  Z_vv: -38.04         # v^2
  Z_vw: 73.93          # |v| w
  Z_rr: -55.75         # r^2
  Z_vr: 93.37          # v r
  N_v: -65.04          # |u| v
  N_r: -39.94          # |u| r
  N_vv: 31.72          # v|v|
  N_vr: -97.93         # |v| r
  N_rr: -6.699         # r|r|
  N_vw: -18.606        # v w
