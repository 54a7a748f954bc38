"""skyfront: constrained multi-objective optimisation (BB-CMOPSO, NSGA-II) in Rust.

``minimize`` runs an optimiser on a built-in test problem (by name, evaluated in Rust with the
GIL released) or on any object shaped like a pymoo ``Problem`` (``n_var``, ``n_obj``,
``n_ieq_constr``, ``xl``, ``xu`` and a vectorised ``_evaluate(X, out)``). ``Optimizer`` is the
same run driven by ask and tell, for evaluations done elsewhere (a Dask cluster, a
simulator). ``Distribution`` gives the uncertainty distributions of Liu's theory. The same seed gives the same front as the Rust API and ``skyfront optimize``.
"""

from ._skyfront import (
    Distribution,
    OptimizeResult,
    Optimizer,
    Problem,
    __version__,
    minimize,
    problem_names,
)

__all__ = [
    "Distribution",
    "OptimizeResult",
    "Optimizer",
    "Problem",
    "__version__",
    "minimize",
    "problem_names",
]
