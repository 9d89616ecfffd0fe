"""Vehicle unit: the 6-DOF rigid-body and hydrodynamic model of eqs (1)-(12), with a payload step."""
