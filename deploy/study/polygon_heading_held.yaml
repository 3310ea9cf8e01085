# The paper's polygon (common/reference: (0,0,0) -> (0,0,15) -> (15,0,15) -> (15,15,15) -> (0,15,15),
# 50 s a leg at 0.3 m/s) with the heading held at 0 throughout, instead of the steps to pi/2 at 100 s
# and pi at 150 s: deploy/study/adaptation.yaml's b_heading_held runs separate what the heading
# steps cost scenario (b) from what the fault does.
waypoints:
  - {position: [0, 0, 0], heading: 0, time: 0}
  - {position: [0, 0, 15], heading: 0, time: 50}
  - {position: [15, 0, 15], heading: 0, time: 100}
  - {position: [15, 15, 15], heading: 0, time: 150}
  - {position: [0, 15, 15], heading: 0, time: 200}
