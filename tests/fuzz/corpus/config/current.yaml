model: time_varying
speed_edges: [0.2, 0.5]
speed_shares: [0.6, 0.35, 0.05]
