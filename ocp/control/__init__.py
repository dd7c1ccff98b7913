"""Control: the minimum-energy law, DISCR3, tuning, strata, computed torque, simulation."""
