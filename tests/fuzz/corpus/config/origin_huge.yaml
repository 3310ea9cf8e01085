type: polygon
origin: [1e308, 0, 0]
