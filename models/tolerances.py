"""Named tolerances: every numerical threshold the library applies, in one place.

A tolerance that decides whether input is accepted, whether a pose is singular, or whether a
result is feasible is a modelling decision: it is named here, with its unit and why it has
its value, and imported where it is used. Test tolerances live in ``tests/tolerances.py``.
"""

from __future__ import annotations

#: |‖v‖ − 1| accepted for a unit vector computed in double precision (a path's frame, a
#: plate's normal) [-]: round-off, not a user's rounding.
UNIT_VECTOR_TOL = 1e-9

# ---- limit checks and round-off slacks (the OCP problems)
#: Slack of the limit checks of a given state (a boundary state of an OCP), relative to the
#: limit (or to the joint range) [-]: a state exactly on a limit is inside, round-off above it
#: too.
LIMIT_SLACK = 1e-12
#: Relative round-off slack of a comparison between two computed times (a horizon's end
#: against a reference's duration) [-]: equal up to round-off counts as equal.
ROUNDOFF_REL = 1e-12
#: Slack of a time comparison against round-off, absolute [s] (the same check near t = 0).
TIME_ROUNDOFF_S = 1e-12
#: Slack before rounding a ratio to a whole count (intervals of a phase, samples of a grid)
#: [-]: a ratio that is an integer up to round-off is not rounded past it.
COUNT_SLACK = 1e-9


# ---- the API's input checks and the unit-mistake warnings (issue 12, items 8 and 11)

#: Largest entry of ``|RᵀR − I|`` and of ``|T[3] − [0 0 0 1]|`` accepted for a pose [-]: a
#: rotation typed with 7 significant digits passes, a scaled or sheared one does not (the
#: CLI's ``ik --pose`` has always used this value).
POSE_ROTATION_TOL = 1e-6
#: A joint value at most this far beyond a joint limit counts as within it [rad]: round-off.
JOINT_LIMIT_TOL = 1e-9
#: An angle field in degrees within this of the radian value of ±45°, ±90°, ±135° or ±180°
#: (e.g. ``alpha_deg = 1.5708``) warns that radians were given [deg]: 4 decimals, as people
#: type π/2.
RADIANS_AS_DEGREES_TOL = 1e-3
#: A length field over this warns that millimetres were given [m]: no painting robot is
#: 10 m long, and 10 m in mm is 1 cm.
MAX_PLAUSIBLE_LENGTH_M = 10.0
#: A mass field over this warns that grams were given [kg]: no link of a painting robot
#: weighs 10 t.
MAX_PLAUSIBLE_MASS_KG = 1e4


# ---- the named-tolerance sweep (issue 11, item 2): thresholds that were inline literals

# geometry: frames, points, arc lengths
#: Largest ``|‖v‖ − 1|`` and ``|a·b|`` accepted for the unit and orthogonal vectors of a
#: user-given frame (a fixed hand, a polyline's normal and tangent, a plate's edges) [-]:
#: round-off, not a user's rounding.
FRAME_TOL = 1e-9
#: Curvature below which a curve counts as straight and N, B, torsion are undefined [1/m].
STRAIGHT_KAPPA = 1e-12
#: Two consecutive polyline vertices closer than this coincide [m]: round-off of O(1) m
#: coordinates.
POINT_COINCIDENCE_TOL_M = 1e-12
#: Round-off accepted beyond the ends ``[0, length]`` of an arc-length argument [m]; the
#: argument is then clipped.
ARC_LENGTH_SLACK_M = 1e-9
#: Largest residual ``|s(u) − s|`` of the arc-length inversion that counts as converged [m]
#: (the iteration itself stops at 1e-14 m; this only flags an irregular curve).
ARC_LENGTH_INVERSION_TOL_M = 1e-9

# joint angles
#: Slack of the joint-angle wraps into the joint range: the number of 2π turns is rounded
#: up with this slack [-] (an angle on the lower limit is not shifted a turn up).
WRAP_TURN_SLACK = 1e-12
#: A wrapped joint angle at most this above its upper limit counts as within it [rad]:
#: the round-off of the 2π shift.
WRAP_LIMIT_SLACK_RAD = 1e-12
#: A DH angle's cosine or sine within this of 0 or ±1 is snapped to it, so the symbolic
#: kinematics stays sparse (``cos(π/2) = 6e-17``) [-].
TRIG_SNAP_TOL = 1e-14

# painting: gun poses, sampled surfaces, deposition
#: Largest ``|‖v‖ − 1|`` and ``|a·b|`` accepted for unit and orthogonal vectors handed in as
#: sample arrays (a gun-pose history's axes, a sampled surface's normals) [-]: data written
#: with about 7 significant digits passes.
SAMPLED_UNIT_TOL = 1e-6
#: Angle below which two unit vectors are interpolated linearly instead of by slerp [rad]:
#: ``sin`` of it would divide round-off.
SLERP_SMALL_ANGLE_RAD = 1e-9
#: Slack of the conservative bin culling of the deposition: a bin this far outside the
#: spray cone (plus the bin's own angular radius) is still kept [rad]: round-off of arccos.
CONE_CULL_SLACK_RAD = 1e-9
#: Shortest trigger-off transit between two strokes [s]: keeps the gun-pose times strictly
#: increasing when two strokes meet (a zero-length transit).
MIN_TRANSIT_S = 1e-3
#: An overlap optimum within this fraction of the scanned range from one of its ends is
#: "at the bound" [-]: well above the bounded minimiser's ``xatol`` (1e-7).
AT_BOUND_REL = 1e-4

# guards against zero
#: Floor of a quantity that must be nonzero (under a square root, a logarithm, a division)
#: [the quantity's unit]: anything above it is a real value, below it an exact zero.
NONZERO_FLOOR = 1e-300

# control: the sampled loop
#: Spectral radii within this of 1 count as marginal, i.e. not (asymptotically) stable [-].
STABILITY_TOL = 1e-9
#: A Taylor coefficient of a Jury quantity larger than this, relative to the largest
#: coefficient (or to 1), is nonzero; the quantity is then not a polynomial of the assumed
#: degree [-].
POLY_COEFF_TOL_REL = 1e-9
#: A polynomial root whose imaginary part is below this counts as real [-]: ``np.roots``'
#: round-off on real roots.
ROOT_IMAG_TOL = 1e-9
#: A real root at most this counts as σ = 0, not as a positive breakpoint [-].
ROOT_POSITIVE_MIN = 1e-12
#: A strata ray point counts as reachable if at most this far outside the workspace [m]:
#: round-off only, stricter than the IK's reach tolerance.
SWEEP_REACH_TOL_M = 1e-12

# NLPs
#: A collocation quadrature weight below this is zero and its stage cost is dropped [-]:
#: the weight of the point at τ = 0 is zero up to round-off.
QUADRATURE_ZERO_WEIGHT = 1e-14
#: A point is "feasible" for the transfer's invariant if no row is violated by more than this,
#: relative to the row's scale [-].
FEASIBLE_RTOL = 1e-9
#: The transfer OCP's optimum may exceed the cost of a feasible point by this much, per unit
#: of the solver's tolerance, relative to that cost [-]: the NLP objective is scaled to O(1)
#: by that cost, and the solver stops with a scaled KKT error ≤ tol (1e-8), so its objective
#: is within ~tol of a local optimum; a factor of 10 leaves room for the complementarity term.
INVARIANT_RTOL_PER_TOL = 10.0


# ---- IK solutions
#: Two IK solutions whose joint angles differ by less than this (after wrapping) are one
#: solution [rad]: the closed form returns duplicates at a singular branch.
IK_DUPLICATE_TOL_RAD = 1e-9

# ---- robot files and exports
#: A DH twist within this of the closed form's (90°, 0°, 0°, −90°, 90°, 0°) counts as it [deg]:
#: round-off of the degree-radian conversion.
DH_TWIST_TOL_DEG = 1e-9
#: Relative slack of the triangle inequality of principal moments of inertia (a + b >= c) [-]:
#: a thin rod (a + b = c exactly) passes despite round-off in the eigenvalues.
INERTIA_TRIANGLE_SLACK = 1e-9
#: |cos pitch| below this is the gimbal lock of roll-pitch-yaw [-]: the roll is set to 0.
GIMBAL_LOCK_TOL = 1e-12

# ---- mesh parts, surface rasters and the film on a mesh
#: A face smaller than this fraction of the largest face's area is degenerate and dropped [-].
MESH_DEGENERATE_AREA_REL = 1e-12
#: A slicing plane this close to the part's extreme (relative to the extent) is moved inside,
#: so that a pass aimed at an edge still meets the mesh [-].
SLICE_EDGE_INSET_REL = 1e-6
#: A ray to a face centroid counts as blocked when it hits a surface this much before the
#: centroid, relative to the nozzle distance [-] (the Embree engine works in single precision).
OCCLUSION_SLACK_REL = 1e-4
#: Section points of one pass closer than this along the pass direction are one point [m]
#: (the shared end of two neighbouring faces' segments).
SLICE_POINT_MERGE_M = 1e-9

# ---- URDF robots and drives (docs/urdf-robots.md)
#: Joint rate at which the smooth Coulomb friction ``coulomb · tanh(q̇ / eps)`` reaches 76 % of
#: its full value [rad/s]: small against working speeds (0.1–3 rad/s), large enough that the
#: OCPs and RK4 at 1 kHz stay smooth (the slope at rest is ``coulomb / eps``).
COULOMB_SMOOTHING_RAD_S = 0.01
#: A URDF ``<axis>`` shorter than this is an error (no direction) [-]; a longer one is
#: normalised, as URDF parsers do.
URDF_AXIS_NORM_TOL = 1e-6
#: An exported link segment shorter than this is drawn as a sphere, not a cylinder [m].
URDF_MIN_SEGMENT_M = 1e-9

# ---- numerical IK (models/robot/ik/numeric.py)
#: A numerical IK solution counts when FK reproduces the target pose to this in position [m].
IK_FK_TOL_M = 1e-9
#: ... and to this in rotation (angle of the residual rotation) [rad].
IK_FK_TOL_RAD = 1e-9
#: The Levenberg–Marquardt iterations of a start stop once both the position error [m] and the
#: rotation error [rad] are below this: round-off level, so that two starts reaching the same
#: solution agree to far better than IK_NUMERIC_DUPLICATE_TOL_RAD.
IK_POLISH_TOL = 1e-13
#: Two numerical solutions whose joint angles differ by less than this (after wrapping) are
#: one [rad]: a polished solution is known to ~1e-13 / σ_min(J), and distinct solutions of a
#: non-singular pose are far more than this apart.
IK_NUMERIC_DUPLICATE_TOL_RAD = 1e-6

# ---- fatrop's linear algebra (issue 17)
#: Pivot tolerance of fatrop's rank-revealing LU of the stage-wise equality constraints
#: (``linsol_lu_fact_tol``; fatrop's default 1e-5) [-]. The terminal state propagates back
#: through the dynamics with coefficients ~h³ (the jerk of a first-order hold): at N = 200
#: of the 0.3 s transfer they fall below 1e-5, fatrop takes the constraints for rank
#: deficient and needs 414 iterations instead of 14. 1e-12 sits far above round-off and
#: below every structural pivot of the benchmarked problems.
FATROP_LU_PIVOT_TOL = 1e-12

# ---- painting OCP on curved rasters and knot files
#: A user's knots that turn by more than this between consecutive chords have a corner [deg]:
#: the painting OCP refuses them as one smooth pass (a constant-speed pass through a corner
#: needs an infinite acceleration).
KNOT_CORNER_DEG = 30.0

# ---- sweeps (studies/sweep)
#: The painting tolerance of the nozzle's position [mm]: the ±0.125 in repeatability the seed
#: calls common for painting robots (ch. II); the same bound as the report's "negligible"
#: position error (studies/report/verdicts.py, POSITION_NEGLIGIBLE_MM).
PAINT_POSITION_TOL_MM = 0.125 * 25.4
#: A closed loop's error has decayed when its largest error in the run's last 10 % is below
#: this share of its largest error overall [-] (an unstable loop's error grows instead).
DECAYED_ERROR_RATIO = 0.5

# ---- the real-time NMPC's iteration cap (issue 17, ocp/robot/mpc.py)
#: A capped real-time solve that stops unconverged is applied if its last iterate violates no
#: row by more than this relative to the row's scale [-]: the inverse form's dynamics are
#: linear (every iterate satisfies them to round-off) and the interior point keeps the
#: torque limits strictly, so a larger violation means something else went wrong.
MPC_ITERATE_VIOLATION_REL = 1e-6
