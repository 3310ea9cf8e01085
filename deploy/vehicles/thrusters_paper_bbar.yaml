# The paper's normalised fault-free thruster configuration matrix B_bar (section 3.1, after
# Omerdic and Roberts 2004), VERBATIM. Rows X Y Z K M N, columns thrusters 1..6.
# It has rank 5 (columns 3 and 4 are equal) and, in the rows X Y Z N, yaw is a fixed mix of surge
# and sway (NOTES item 6): kept for the allocation example of paper section 4.3 and its tests,
# not for the closed loop (use thrusters_default.yaml).
name: paper_b_bar
dofs: X Y Z K M N
normalised_matrix:
  - [ 0.5,    0.5,    0.0,    0.0,    0.0,     0.0   ]
  - [ 0.0,    0.0,    0.0,    0.0,    1.0,     0.0   ]
  - [ 0.0,    0.0,    0.3333, 0.3333, 0.0,     0.3333]
  - [ 0.0,    0.0,    0.1191, 0.1191, 0.3047, -0.4571]
  - [-0.113,  0.113,  0.1701, 0.1701, 0.0,     0.4338]
  - [ 0.2193, 0.2193, 0.0,    0.0,    0.5613,  0.0   ]
