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
