# Default closed-loop thruster layout of the Deep-sea Warrior HOV model (docs: NOTES item 6).
# The paper's printed B_bar (thrusters_paper_bbar.yaml) has rank 5 and cannot turn the vehicle
# independently, so the closed loop uses this documented geometry instead. Body frame: x forward,
# y starboard, z down; positions in m, directions unit vectors of positive thrust, max_thrust in N
# (the thrust at normalised T = 1). Columns of the effectiveness matrix are
# max_thrust * [d ; r x d]; the rows X Y Z N are normalised by their absolute row sums.
#
# Numbering follows the paper: thrusters 1 and 2 are the two stern main thrusters, the ones that
# lose 40 % in the paper's fault (W = diag(0.6 0.6 1 1 1 1)).
# Surge, sway, heave and yaw are independently controllable; the horizontal plane has one
# redundant direction (mains differential against tunnels differential) and the vertical pair one
# (a pitch couple, pitch being uncontrolled); losing any single thruster leaves all four DOF
# controllable (tests/unit/thruster_geometry_test.cpp).
#
# Max thrusts: sized on the paper's scenario (docs/MODEL.md, "Thruster sizing"). The legs need little
# (about 1.7 kN of sway and 3 kNm of yaw in steady state); the two pi/2 heading steps set the sizes:
# the turn needs up to ~70 kNm of yaw moment and, through the heave-yaw coupling Z'_rr r^2, up to
# ~15 kN of heave force. With these values the MPC-driven run (scenario a) saturates only during
# the heading steps, and after the fault the weighted pseudo-inverse exceeds |T| = 1 there.
name: deep_sea_warrior_default
dofs: X Y Z N
thrusters:
  - {name: main_port,     position: [-4.0, -1.2, 0.0], direction: [1, 0, 0], max_thrust: 6000.0}  # 1
  - {name: main_stbd,     position: [-4.0,  1.2, 0.0], direction: [1, 0, 0], max_thrust: 6000.0}  # 2
  - {name: vertical_fore, position: [ 2.5,  0.0, 0.0], direction: [0, 0, 1], max_thrust: 8000.0}  # 3
  - {name: vertical_aft,  position: [-2.5,  0.0, 0.0], direction: [0, 0, 1], max_thrust: 8000.0}  # 4
  - {name: tunnel_bow,    position: [ 3.5,  0.0, 0.0], direction: [0, 1, 0], max_thrust: 10000.0}  # 5
  - {name: tunnel_stern,  position: [-3.5,  0.0, 0.0], direction: [0, 1, 0], max_thrust: 10000.0}  # 6
