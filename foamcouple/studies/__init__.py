"""Studies: many runs of a scene and what they say together (issue 31, item 2) — ``foamcouple study``,
``validate`` and ``sensitivity`` as Python functions.

Each verb takes a typed request, a frozen dataclass whose fields are the verb's options with the command line's
defaults (the CLI builds it from its arguments; a Python caller makes it), and where the runs execute, an
:class:`Engine` (:mod:`.executor`: in this process, a local Dask cluster or a Dask scheduler):

- :func:`run_study` (:class:`StudyRequest`, :mod:`.study`): a scene over parcel counts, time steps and a grid of
  scene keys, the error of each run against the finest of its group;
- :func:`run_validation` (:class:`ValidationRequest`, :mod:`.validate`): the Tsuji et al. (1984) pipe flows
  against the paper's data, with one run per physics switch;
- :func:`run_sensitivity` (:class:`SensitivityRequest`, :mod:`.sensitivity`): Sobol' indices of a scene's results
  to input ranges, with bootstrap intervals and the run noise; :func:`sobol_of_function` for any picklable
  function of a parameter dict.

Each ``run_*`` checks its request whole before the first run (``plan_*``, which writes nothing), with the one-line
errors the command line prints, then sets up, runs and posts every run through the verbs (:mod:`foamcouple.verbs`)
and returns its table's rows. The single-run report, plots, budgets and profiles are :mod:`foamcouple.post`.
"""

from foamcouple.studies.executor import Engine
from foamcouple.studies.sensitivity import SensitivityRequest, plan_sensitivity, run_sensitivity, sobol_of_function
from foamcouple.studies.study import StudyRequest, plan_study, run_study
from foamcouple.studies.validate import ValidationRequest, plan_validation, run_validation

__all__ = ["Engine", "SensitivityRequest", "StudyRequest", "ValidationRequest", "plan_sensitivity", "plan_study",
           "plan_validation", "run_sensitivity", "run_study", "run_validation", "sobol_of_function"]
