"""Job files: one TOML file describes a study (robot, part, path, process, stages) and runs it.

``load_job(path) -> Job`` reads and checks a job file (:mod:`studies.jobs.load`);
``run_job(job, out_dir) -> JobResult`` runs its stages (:mod:`studies.jobs.run`), the same as
``spraybench run JOB.toml --out DIR``. The fields: :mod:`studies.jobs.spec` and
``docs/job-file.md``.
"""

from spraybench.studies.jobs.load import load_job, parse_job
from spraybench.studies.jobs.run import JobResult, run_job
from spraybench.studies.jobs.spec import Job

__all__ = ["Job", "JobResult", "load_job", "parse_job", "run_job"]
