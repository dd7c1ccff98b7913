"""The one registry of studies: report order, the ``--only`` keys, and which run longest.

Each entry names a module with ``run(out_dir, *, quick=False) -> StudyResult`` (see
:mod:`studies.base`). The report (:mod:`studies.report.build`) runs them in this order; the
CLI's ``report --only KEY`` takes the keys. Keys are a user interface and stay as they are
when a module moves.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class StudyEntry:
    """One study of the report.

    Attributes:
        key: the name ``report --only`` takes.
        module: the module path below ``spraybench.studies``.
        description: one line, shown while the report runs.
        weight: its rough share of the report's time (larger first when studies run in
            parallel, so that the workers finish together); it orders, it does not measure.
    """

    key: str
    module: str
    description: str
    weight: int = 1

    @property
    def import_name(self) -> str:
        """The absolute import name of the module."""
        return f"spraybench.studies.{self.module}"


#: Every study, in report order.
STUDIES: tuple[StudyEntry, ...] = (
    StudyEntry("paths_study", "paths.study",
               "paths and teach-in: arc lengths, margins, teach-in deviations"),
    StudyEntry("scenarios_study", "control.scenarios",
               "chapter 7: the five scenarios in closed loop (Figs 7.6–7.27)", weight=3),
    StudyEntry("strata_study", "control.strata",
               "chapter 4: inertia trace, strata and updating policies", weight=2),
    StudyEntry("law_study", "control.law",
               "minimum-energy law: derivation, OCP convergence, DISCR3, tuning"),
    StudyEntry("ocp_study", "ocp.transfer",
               "full nonlinear OCP: transfer vs the law, torque limits, tau multi-start, "
               "IPOPT vs fatrop, NMPC", weight=5),
    StudyEntry("paint_study", "ocp.paint",
               "painting OCPs: path constraints, free roll and ramp-up, against the reference "
               "in closed loop", weight=4),
    StudyEntry("model_checks", "robot.model_checks",
               "N–E against Lagrange and Pinocchio; operation counts"),
    StudyEntry("arms_study", "robot.arms",
               "URDF arms (UR5, PUMA 560) beside the seed: law, closed loop, transfer OCP",
               weight=2),
    StudyEntry("overlap", "coating.overlap",
               "coating: CV of an infinite raster against the pass overlap"),
    StudyEntry("arcing", "coating.arcing",
               "coating: the seed's claim that arcing 45° wastes 65% of paint"),
    StudyEntry("sensitivity", "coating.sensitivity",
               "coating: film against standoff and speed errors"),
    StudyEntry("plate", "coating.plate", "coating: the seed's 3-pass plate", weight=3),
    StudyEntry("jobs_study", "jobs.study",
               "job files: the seed plate, a curved panel and a step panel through teach-in, "
               "closed loop, OCP and coat", weight=3),
    StudyEntry("coatopt", "coating.coatopt",
               "coating: coat-optimal motion against the 50 % rule, the optimum overlap and "
               "a kinematic speed optimum", weight=4),
    StudyEntry("robustness", "sweep.robustness",
               "robustness: 10,000 runs of mass mismatch and sensor noise, T and rate against "
               "h/T < 1/2 (on Dask)", weight=4),
)


def study_keys() -> list[str]:
    """The ``--only`` keys, in report order."""
    return [s.key for s in STUDIES]
