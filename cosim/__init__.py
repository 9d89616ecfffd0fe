"""Fixed-step FMI 2.0 co-simulation master for the adaptive underwater-vehicle mission."""
