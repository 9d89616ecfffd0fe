"""Code shared by several units: kinematics, thruster geometry and characteristic, the FMI base slave."""
