"""Navigation unit: the sensors between the vehicle and the controller (sampling, delay, noise, bias)."""
