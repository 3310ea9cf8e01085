# Example waypoint file for `reference: {type: waypoints, file: waypoints_square.yaml, speed: 0.3}`.
# This is the paper's polygonal line (section 4.1, NOTES item 1) written as waypoints: at the
# default speed of 0.3 m/s each 15 m leg takes 50 s, so the arrival times are 0, 50, 100, 150,
# 200 s and, with heading_mode: step (the heading of a waypoint applies from its arrival on), the
# trajectory equals {type: polygon}.
#
# Each waypoint: position [x, y, z] (m, inertial NED, z down), heading psi (rad), and optionally
# either time (arrival time, s) or speed (m/s on the leg ending at this waypoint).
waypoints:
  - {position: [0.0, 0.0, 0.0], heading: 0.0}
  - {position: [0.0, 0.0, 15.0], heading: 0.0}
  - {position: [15.0, 0.0, 15.0], heading: 1.5707963267948966}
  - {position: [15.0, 15.0, 15.0], heading: 3.141592653589793}
  - {position: [0.0, 15.0, 15.0], heading: 3.141592653589793}
