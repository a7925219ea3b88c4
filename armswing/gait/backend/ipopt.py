"""IPOPT as the search runs it: every option it gets, its solver per problem and stage,
and one run.

The options are assembled here only: the ``solver`` section's, the linear solver's
(armswing's KKT solver, :mod:`armswing.gait.backend.arrowhead`), those of each stage
(:data:`STAGE_OPTIONS`) and of the ladder (:data:`LADDER_OPTIONS`); the user's raw
``solver.ipopt`` options come last and win. :mod:`armswing.ipopt_options` checks the
raw ones against IPOPT's own table when a configuration is read.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from armswing import interrupts
from armswing.gait.backend import arrowhead
from armswing.gait.backend.compiled import library_solver, lookup, ready_library
from armswing.gait.backend.hessian import lagrangian_hessian
from armswing.gait.backend.jacobian import constraint_jacobian
from armswing.gait.nlp.duals import Duals
from armswing.gait.results.records import IpoptRun
from armswing.heartbeat import heartbeat

#: a refinement starts at a screened optimum, close to the full-grid one: a small
#: barrier (docs/performance.md, "Screening")
REFINE_OPTIONS = {"ipopt.mu_init": 1e-4}

#: a generated start on the coarse grid: a small barrier too, so that the first
#: iterations do not push every start off its active bounds (docs/performance.md)
SCREEN_OPTIONS: dict = {"ipopt.mu_init": 1e-4}

#: a solve whose multipliers are carried in (:class:`~armswing.gait.nlp.duals.WarmStart`):
#: start from them, with a small barrier and small pushes off the bounds
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-5,
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6,
}

#: the options of each stage of :func:`nlp_solver`, under the user's raw ones
STAGE_OPTIONS = {"cold": {}, "screen": SCREEN_OPTIONS, "refine": REFINE_OPTIONS,
                 "warm": WARM_OPTIONS}  # fmt: skip

#: raw IPOPT options of the ladder's problems above the paper's (a user's own win):
#: on its fine grids IPOPT's iteration matrix is nearly singular without IPOPT
#: noticing, and a permanent perturbation of the constraint block keeps the first
#: steps short (docs/performance.md, "Path families")
LADDER_OPTIONS = {"perturb_always_cd": "yes"}

#: iterations of a solve confined to a box (:mod:`armswing.gait.ladder.trust`) at
#: most: a box that does not converge is halved, so a long one only delays that
BOX_MAX_ITER = 500

#: seconds between two looks for a library compiling in the background
RECHECK_S = 5.0

#: a solver build (graph and derivatives, no library) longer than this is logged
BUILD_NOTICE_S = 1.0


def solver_options(solver_cfg) -> dict:
    """CasADi ``nlpsol`` options from the ``solver`` section (raw IPOPT ones last)."""
    opts = {
        "print_time": False,
        "error_on_fail": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.tol": float(solver_cfg.tol),
        "ipopt.max_iter": int(solver_cfg.max_iter),
        "ipopt.max_wall_time": float(solver_cfg.max_wall_time),
    }
    raw = dict(solver_cfg.ipopt)
    opts.update(linear_solver_options(solver_cfg.linear_solver, raw))
    for key, value in raw.items():
        opts[f"ipopt.{key}"] = value
    return opts


def linear_solver_options(linear_solver: str, raw: dict) -> dict:
    """The options that make IPOPT use ``linear_solver``: for ``arrowhead`` the
    compiled library through IPOPT's MA27 interface, unless the raw IPOPT options
    (``raw``, without the ``ipopt.`` prefix) choose a linear solver themselves;
    nothing for ``mumps`` (IPOPT's default)."""
    if linear_solver != "arrowhead" or "linear_solver" in raw:
        return {}
    path = arrowhead.library()
    if path is None:
        return {}
    opts = {"ipopt.linear_solver": "ma27", "ipopt.hsllib": str(path)}
    if "linear_system_scaling" not in raw:  # MA27's default, MC19, is HSL's own
        opts["ipopt.linear_system_scaling"] = "none"
    return opts


def nlp_solver(
    problem, log=None, stage: str = "cold", boxed: bool = False, structured: bool = True
) -> ca.Function:
    """The IPOPT solver of ``problem`` for ``stage`` (built once, kept on the problem).

    ``stage`` picks the options (:data:`STAGE_OPTIONS`): ``"cold"`` (a generated start
    on the full grid), ``"screen"``, ``"refine"`` (a start at an optimum) or ``"warm"``
    (one with its multipliers); ``boxed`` (a trust region's box) caps the iterations
    at :data:`BOX_MAX_ITER`. ``solver.build``: ``sx`` and ``map`` hand CasADi's graph
    to IPOPT, ``compiled`` the cached C library of the mapped graph
    (:mod:`armswing.gait.backend.compiled`), ``sx`` meanwhile while it compiles in
    the background, and the library once it is ready. ``structured``: the structured
    Hessian and Jacobian where they apply, else CasADi's (a problem's solvers all
    use the same).
    """
    cache = problem.solvers
    if cache.setdefault("structured", structured) != structured:
        raise ValueError("this problem's solvers were built with the other derivatives")
    kind = f"ipopt_{stage}_boxed{BOX_MAX_ITER}" if boxed else f"ipopt_{stage}"
    _switch_when_ready(problem, log)
    if kind not in cache:
        tic = time.perf_counter()
        opts = {**STAGE_OPTIONS[stage], **solver_options(problem.config.solver)}
        if boxed:
            opts["ipopt.max_iter"] = min(int(opts["ipopt.max_iter"]), BOX_MAX_ITER)
        if "library" not in cache:
            build, library = problem.config.solver.build, None
            if build == "compiled":
                tr = problem.transcription("compiled")
                nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
                unpaid = None if compile_pays(problem) else (
                    "its C library is compiled in the background only for the quartic "
                    "without constraint-only instants (docs/performance.md)")  # fmt: skip
                library, pending = lookup(nlp, log, f"the {problem.samples}-instant NLP",
                                          unpaid, _derivatives_of(problem, tr))  # fmt: skip
                build = "compiled" if library is not None else "sx"
                if pending is not None:
                    cache["pending"] = (pending, time.monotonic() + RECHECK_S)
            cache["library"] = library
            cache["transcription"] = problem.transcription(build)
        library, tr = cache["library"], cache["transcription"]
        sizes = (tr.x.size1(), tr.p.size1(), tr.g.size1())
        if library is not None and (solver := library_solver(library, sizes, opts)) is not None:
            cache[kind] = solver
        else:
            if library is not None:  # unusable: the sx build from now on
                cache["library"], tr = None, problem.transcription("sx")
                cache["transcription"] = tr
            nlp = {"x": tr.x, "p": tr.p, "f": tr.f, "g": tr.g}
            if (derivatives := _derivatives_of(problem, tr)) is not None:
                opts = {**opts, **derivatives()}
            what = f"building the {problem.samples}-instant NLP's graph and its derivatives"
            if problem.config.solver.build == "jit":
                what += " (compiling the per-instant kernel's derivatives it needs)"
            with heartbeat(log, what):
                cache[kind] = ca.nlpsol("gait", "ipopt", nlp, opts)
            elapsed = time.perf_counter() - tic
            if log is not None and elapsed > BUILD_NOTICE_S:
                log(f"  built the {problem.samples}-instant NLP's graph and its derivatives "
                    f"({elapsed:.1f} s)")  # fmt: skip
    return cache[kind]


def _derivatives_of(problem, tr):
    """A builder of the NLP's structured derivatives, by nlpsol option: the Lagrangian
    Hessian (:mod:`armswing.gait.backend.hessian`) and the constraint Jacobian
    (:mod:`armswing.gait.backend.jacobian`), built once per problem; or None where CasADi's
    own are used (path families)."""
    if tr.row_layout is None or not problem.solvers["structured"]:
        return None

    def build() -> dict:
        if "derivatives" not in problem.solvers:
            problem.solvers["derivatives"] = {
                "hess_lag": lagrangian_hessian(problem, tr.row_layout),
                "jac_g": constraint_jacobian(problem, tr.row_layout),
            }
        return problem.solvers["derivatives"]

    return build


def compile_pays(problem) -> bool:
    """Whether a background compile of ``problem``'s library pays for itself: the
    quartic without constraint-only instants. A family with corrections has several
    times the quartic's C code for a small gain per iteration, and constraint-only
    instants are one speed's; their library is used when it is in the cache, and
    compiled in the foreground with ``ARMSWING_BACKGROUND_COMPILE=0``
    (docs/performance.md)."""
    return problem.family.extra == 0 and problem.constraint_instants.size == 0


def _switch_when_ready(problem, log) -> None:
    """Use the compiled library of ``problem`` once its background compile is done."""
    cache = problem.solvers
    pending = cache.get("pending")
    if pending is None or time.monotonic() < pending[1]:
        return
    library = ready_library(pending[0])
    if library is None:
        cache["pending"] = (pending[0], time.monotonic() + RECHECK_S)
        return
    for kind in [k for k in cache if k.startswith("ipopt_")]:
        del cache[kind]
    cache.update(library=library, transcription=problem.transcription("compiled"), pending=None)
    if log is not None:
        log(f"the C library of the {problem.samples}-instant NLP is ready; using it from now on")


def ipopt_run(solver, tr, x0: np.ndarray, V: float, duals: Duals | None = None,
              radius: float | None = None) -> IpoptRun:  # fmt: skip
    """One IPOPT run from ``x0`` at speed ``V`` (and from the multipliers ``duals``,
    for a solver of the ``"warm"`` stage), within ``radius`` of ``x0`` if given (the
    box is a bound of the call, not of the NLP: nothing is rebuilt)."""
    # a recorded signal is raised before IPOPT starts as well as after it returns, so
    # that one swallowed while CasADi built the solver cannot start another IPOPT run
    interrupts.check()
    tic = time.perf_counter()
    x0 = np.clip(x0, tr.lbx, tr.ubx)
    lbx, ubx = tr.lbx, tr.ubx
    if radius is not None:
        lbx, ubx = np.maximum(lbx, x0 - radius), np.minimum(ubx, x0 + radius)
    start = {}
    if duals is not None:
        start["lam_g0"], start["lam_x0"] = duals.onto(tr.rows, tr.lbx.size)
    sol = solver(x0=x0, p=tr.parameters(V), lbx=lbx, ubx=ubx, lbg=tr.lbg, ubg=tr.ubg, **start)
    interrupts.check()  # IPOPT swallows Ctrl-C: raise it again here
    elapsed = time.perf_counter() - tic
    stats = solver.stats()
    x = np.array(sol["x"], dtype=float).ravel()
    status = str(stats.get("return_status", "unknown"))
    ended = Duals(
        np.array(sol["lam_g"], dtype=float).ravel(),
        np.array(sol["lam_x"], dtype=float).ravel(),
        tr.rows,
    )
    its = int(stats.get("iter_count", 0))
    return IpoptRun(x, status, its, float(sol["f"]), elapsed, ended if tr.rows else None)
