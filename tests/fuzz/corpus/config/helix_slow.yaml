type: helix
radius: 5
angular_rate: 1e-100
