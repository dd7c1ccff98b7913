"""The computed-torque controller exported as a self-contained C99 library (CasADi codegen)."""
