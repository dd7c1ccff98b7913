"""Every numerical tolerance of the test suite, in one place, with its reason."""

#: FK/Jacobian/IK agreement: pure trigonometry, a few roundings of O(1) numbers.
KIN_ATOL = 1e-12
#: Dynamics agreement between independent implementations, absolute [N m, kg m^2]. Torques
#: reach O(1e3) N m on the seed robot, so round-off is O(1e-13 * 1e3).
DYN_ATOL = 1e-10
#: The issue's requirement for N–E against Lagrange.
NE_VS_LAGRANGE_ATOL = 1e-10
#: Central finite differences with step 1e-6 on O(1) functions: truncation O(h^2)=1e-12,
#: round-off O(eps/h)=1e-10.
FD_STEP = 1e-6
FD_ATOL = 1e-7
#: Quadrature and closed forms: composite Gauss–Legendre on O(1) integrands, ~1e-15.
QUAD_ATOL = 1e-12
#: AD expressions against closed forms: a few roundings of O(1) numbers.
ROUNDOFF_ATOL = 1e-13
#: Central differences along a path [m]: truncation O(h²·f''') = 1e-12, round-off
#: O(eps/h) = 1e-10 for O(1) quantities.
PATH_FD_STEP = 1e-6
PATH_FD_ATOL = 1e-7
#: FK of an IK solution along a path reproduces the commanded pose.
POSE_ATOL = 1e-10

# ---- optimal control (tests/test_ocp_*.py)
#: Relative round-off of a handful of O(1) double operations.
REL_ROUNDOFF = 1e-13
#: States and controls of an OCP solved with IPOPT at tol = 1e-12 on a problem whose optimum
#: is known exactly: the interior-point iterate is within ~1e-10 of it (barrier parameter
#: driven to ~tol, O(1) multipliers); we allow 1e-8 for the O(1e2) amplification of the
#: terminal constraints' conditioning.
OCP_SOLVER_ATOL = 1e-8
#: Relative agreement of two solvers' objectives on the same NLP, each converged to tol = 1e-8
#: on the O(1)-scaled problem.
OCP_SOLVER_AGREEMENT = 1e-6
#: States of IPOPT and fatrop on the torque-limited transfer at tol = 1e-8: measured 3e-13 apart
#: (both take the same 14 iterations). The bound leaves room for the primal error of an active
#: inequality with a small multiplier, which scales like √μ: with the RK4-stage cost quadrature
#: the two solvers ended 1e-3 apart at tol = 1e-8 while their objectives agreed to 2e-9.
OCP_STATE_AGREEMENT = 1e-6

# ---- independent re-computations of report numbers (tests/test_*_study.py)
#: The same closed loop simulated twice, by the simulator's compiled C step and by NumPy calls
#: of the robot's functions: measured 1e-17 rad apart on the line; the stable loop damps the
#: round-off, so 1e-12 rad leaves margin without hiding a changed update or gain.
SIMULATION_AGREEMENT = 1e-12

# ---- URDF robots (tests/test_urdf_robots.py)
#: The issue's requirement: our model against Pinocchio loading the same URDF, relative to the
#: size of the quantity (the norm over a state's entries).
URDF_PIN_RTOL = 1e-10
#: Load, export, load again: only the 15 significant digits of the export's numbers differ.
URDF_ROUNDTRIP_RTOL = 1e-12

# ---- numerical IK (tests/test_ik_numeric.py)
#: A numerical IK solution matches a closed-form one when their angles agree to this [rad]:
#: both are polished to round-off, so they agree to ~1e-13 / σ_min(J); 1e-7 leaves room for
#: a condition number of 1e6 and stays far below the distance between distinct solutions.
IK_MATCH_ATOL = 1e-7
#: Poses whose closed-form solutions all have |sin q5|, |sin q3| and the wrist point's distance
#: from the base axis [m] above this are "away from singularities": near one, the solutions
#: are nearly a continuum and their Levenberg-Marquardt basins are thin (the benchmark reports
#: the success rate on every pose, singular ones included).
IK_NONSINGULAR_MARGIN = 1e-2
# ---- the exported C controller (tests/test_export.py)
#: The C library and the Python controller evaluate the same CasADi expressions, compiled by
#: gcc -O2 against CasADi's VM: only the order of a few roundings differs. The issue's bound,
#: relative to the state's largest torque (at least 1 N m).
EXPORT_REL = 1e-12
#: The closed loop in C (the library's controller and forward dynamics, RK4 by hand) against
#: the simulator's compiled loop, 500 steps [rad, rad/s]: the same operations in the same
#: order; measured identical bit for bit with gcc on x86-64, bounded here by round-off that a
#: different compiler's reordering (e.g. FMA contraction) may add over the run.
EXPORT_LOOP_ATOL = 1e-11
