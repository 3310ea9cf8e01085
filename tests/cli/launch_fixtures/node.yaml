# Placeholder node config for the launcher tests (passed on as --config).
vehicle_id: 1
