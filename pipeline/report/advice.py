"""The skill report's verdict, and what to change: each finding against :data:`BOUNDS`, and the config
keys that would make a poor one good.

One line per finding -- each skill's fit and growth, each controller's execution -- poor findings first,
and under every poor figure ``**What to change:**`` lines naming the config keys, which way, and why
(their current values are the report stage's config).  The findings are the records of
:mod:`pipeline.report.skill_records`; :mod:`pipeline.report.own_skill` puts the verdict at the top of
the skill report.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from idmp import StopCriterion, sizing
from idmp.control import ControllerKind
from pipeline.contracts.plan import Plan
from pipeline.contracts.runs import library_kind
from pipeline.contracts.stage import StageConfig
from pipeline.processing.preprocess import AUTO_SAMPLES, SAMPLES_PER_SECOND, samples_for
from pipeline.report.skill_records import MM, Execution, Fit, SkillCase, mm


@dataclass(frozen=True)
class Bounds:
    """What the verdicts call good: the one place they come from.

    A pen line is about 1 mm wide: a skill within half of it on average (0.5 mm RMS) draws over the
    demonstration's own line, and no point further off than two line widths (2 mm max) is what a
    writing or reaching skill tolerates.  Execution adds to the skill's error, so tracking must stay
    well below the fit's bound (0.1 mm RMSE); and the envelope is the controller's promise
    (``controller.envelope``, or ``controller.pen_bound``): a run outside it broke that promise, however
    small its error.
    """

    fit_rms_mm: float = 0.5
    fit_max_mm: float = 2.0
    tracking_rmse_mm: float = 0.1
    envelope_violations: int = 0

    def fit_good(self, f: Fit) -> bool:
        """Whether the fit is within both bounds, RMS and max."""
        return f.rms_mm <= self.fit_rms_mm and f.max_mm <= self.fit_max_mm

    def left_envelope(self, ex: Execution) -> bool:
        """Whether the run was outside its envelope more often than allowed."""
        return ex.get("envelope_violations") > self.envelope_violations

    def tracking_poor(self, ex: Execution) -> bool:
        return ex.tracking_mm > self.tracking_rmse_mm

    def run_good(self, ex: Execution) -> bool:
        """Whether the run completed, inside its envelope and on its path."""
        return ex.completed and not self.left_envelope(ex) and not self.tracking_poor(ex)


BOUNDS = Bounds()
#: Verdict lines per kind of finding (poor findings first); the tables below hold every one.
MAX_VERDICT_LINES = 12
#: The controllers with a network and a barrier term: their envelope is theirs to keep.
NN_KINDS = (ControllerKind.adaptive_nn, ControllerKind.incremental_nn)


def _change(text: str) -> str:
    return f"  - **What to change:** {text}"


def fit_advice(sc: SkillCase, cfg: StageConfig, bounds: Bounds = BOUNDS) -> list[str]:
    """The config keys that would make a poor fit good, which way, and why ([] for a good fit)."""
    f, g, T = sc.idmp, sc.growth, sc.duration_s
    if bounds.fit_good(f):
        return []
    out = []
    if g.capped:
        auto = sizing.increments_for(f.n_kernels)
        if g.cap == 0:
            out.append(
                "raise `idmp.max_increments` (now 0: nothing was grown, the skill is the bare DMP); "
                f"`idmp.max_increments=auto` allows {auto}, as many as the base's kernels"
            )
        elif cfg.idmp.max_increments != sizing.AUTO and auto > g.cap:
            out.append(
                f"`idmp.max_increments=auto` (raise it from {g.cap}, all used before the tolerance was "
                f"reached; auto allows {auto}, as many as the base's kernels)"
            )
        else:
            out.append(
                f"raise `idmp.max_increments` (now {g.cap}, all used before the tolerance was reached), "
                f"e.g. to {2 * g.cap}"
            )
    most = sizing.kernels_for(T)  # the most kernels `dmp.n_kernels=auto` tries
    if f.n_kernels < most:
        spacing = f"one per {T / f.n_kernels:.2g} s: detail between kernels is rounded off"
        tries = f"up to {most} for this {T:.3g} s demonstration, {sizing.MAX_KERNELS_PER_SECOND:g} per second"
        auto_tol = f"`dmp.auto_tol` (now {mm(cfg.dmp.auto_tol * MM)})"
        if cfg.dmp.n_kernels == sizing.AUTO:
            out.append(f"lower {auto_tol}: auto chose {f.n_kernels} kernels, {spacing}; it tries {tries}")
        else:
            gains = (
                "" if cfg.dmp.K == sizing.AUTO else " with `dmp.K=auto dmp.D=auto`, the gains that go with it"
            )
            out.append(
                f"`dmp.n_kernels=auto` (raise it from {f.n_kernels}, {spacing}; auto takes the fewest "
                f"kernels whose DMP is within {auto_tol} RMS of the demonstration, {tries}){gains}"
            )
    tight = f"{bounds.fit_rms_mm / 2 / MM:g}"  # half the bound: the fit it stops at is inside it
    if g.reached and g.criterion is StopCriterion.sum:
        out.append(
            f"`idmp.criterion=rms idmp.tol={tight}` (the sum criterion's tolerance {g.tol:g} grows with "
            f"the sample count: it stopped the growth at RMS {mm(f.rms_mm)})"
        )
    elif g.reached and (f.rms_mm > bounds.fit_rms_mm or g.criterion is StopCriterion.max):
        out.append(
            f"lower `idmp.tol` (now {g.value(g.tol)}, {g.criterion.value}) below the "
            f"{bounds.fit_rms_mm:g} mm RMS bound, e.g. `idmp.tol={tight}`: growth stopped at a tolerance "
            "above it"
        )
    elif g.reached:
        out.append(
            f"`idmp.criterion=max idmp.tol={bounds.fit_max_mm / MM:g}` (growth stops on the RMS, which one "
            f"bad spot -- {mm(f.max_mm)} at {f.worst_s:.3g} s -- hardly moves)"
        )
    rate = len(sc.skill.t) / T if T > 0 else float("inf")
    if cfg.align.n_samples != AUTO_SAMPLES and rate < SAMPLES_PER_SECOND:
        out.append(
            f"`align.n_samples=auto` (raise it from {len(sc.skill.t)} points, {rate:.3g} per second: on a "
            f"coarse grid the fit stalls; auto gives {samples_for(T)}, {SAMPLES_PER_SECOND:g} per second)"
        )
    return [_change(a) for a in out]


def _envelope_advice(ex: Execution, cfg: StageConfig, kind: ControllerKind) -> list[str]:
    """How to widen the envelope a run left: its start for a network still learning, else its width.

    With ``controller.pen_bound`` the envelope is fitted to each plan (:func:`idmp.control.fit_envelope`):
    its final width ``vinf`` follows from the bound, and ``v0`` is only its ratio to the start's, so the
    width is widened by raising the bound.
    """
    env, pen, sim = cfg.controller.envelope, cfg.controller.pen_bound, cfg.sim
    peak = ex.get("envelope_max_frac")
    first, last = ex.outside or (float("nan"), float("nan"))
    out = []
    # A network's learning transient (sim.first_window, the window its first-second error measures)
    # needs a wider start of the envelope; a baseline learns nothing, so only its width is a choice.
    if kind in NN_KINDS and first <= sim.first_window:
        v0 = float(f"{env.v0 * peak * 1.2:.2g}")  # 20 % above what the peak needed
        now = (
            f"now {env.v0:g} rad, the bound at the start"
            if pen is None
            else f"now {env.v0:g}: the start is v0 / vinf = {env.v0 / env.vinf:.3g} times the fitted width"
        )
        out.append(
            f"raise `controller.envelope.v0` ({now}) to about {v0:g}: the run left the envelope at "
            f"{first:.3g} s, while the controller was still learning the arm; or lower "
            f"`controller.envelope.kappa` (now {env.kappa:g} 1/s), so it tightens later"
        )
    if kind not in NN_KINDS or not last <= sim.first_window:
        if pen is not None:
            wider = float(f"{pen * peak * 1.2:.2g}")  # the fitted envelope scales with the bound
            out.append(
                f"only if the pen up to {pen * peak * MM:.2g} mm off the plan is acceptable for the task: "
                f"widen the envelope, raise `controller.pen_bound` (now {mm(pen * MM)}) to about "
                f"{wider:g} ({mm(wider * MM)}); `controller.envelope.vinf` is fitted to it"
            )
        else:
            vinf = float(f"{env.vinf * peak * 1.2:.2g}")
            v0 = "" if vinf <= env.v0 else f" (and `controller.envelope.v0` at least as much, now {env.v0:g})"
            out.append(
                f"only if an error of {env.vinf * peak:.2g} rad is acceptable for the task: widen the "
                f"envelope, raise `controller.envelope.vinf` (now {env.vinf:g} rad) to about {vinf:g}{v0}"
            )
    return out


def run_advice(ex: Execution, cfg: StageConfig) -> list[str]:
    """The config keys that would keep a run inside its envelope and on its path ([] for a good run)."""
    if BOUNDS.run_good(ex):
        return []
    kind, c, sim = library_kind(ex.entry.controller), cfg.controller, cfg.sim
    outside = BOUNDS.left_envelope(ex)
    out = []
    if kind not in NN_KINDS:
        why = "nothing in it keeps the error inside the envelope" if outside else "it learns nothing"
        out.append(
            f"execute with `incremental_nn` (`controller.methods=[incremental_nn]`): `{ex.name}` is a "
            f"baseline ({why}); or stiffen it: raise `controller.{kind.value}.kp` (now "
            f"{getattr(c, kind.value).kp:g}) and `controller.{kind.value}.kd`"
        )
    elif BOUNDS.tracking_poor(ex):
        out.append(
            f"raise `controller.nn.gamma` (now {c.nn.gamma:g}): the network adapts faster and leaves less "
            "error to the feedback (check the envelope again: too high a gain rings)"
        )
    if outside:
        out += _envelope_advice(ex, cfg, kind)
    if not ex.completed:
        out.append(
            f"{'' if sim.time_scaling else '`sim.time_scaling=true` with '}a lower `sim.torque_budget` (now "
            f"{sim.torque_budget:g}): a plan that asks for more of `sim.tau_max` is executed that much slower"
        )
        if ex.entry.violated and sim.stop_on_violation:
            out.append(
                "`sim.stop_on_violation=false`, to see the whole run (it stopped at its first violation)"
            )
    return [_change(a) for a in out]


def fit_line(sc: SkillCase, named: bool) -> str:
    f = sc.idmp
    dmp = "" if sc.dmp is None else f" (the DMP alone: RMS {mm(sc.dmp.rms_mm)}, max {mm(sc.dmp.max_mm)})"
    return (
        f"- Fit{f' (`{sc.case}`)' if named else ''}: {'good' if BOUNDS.fit_good(f) else '**poor**'} — RMS "
        f"{mm(f.rms_mm)}, max {mm(f.max_mm)} (bounds {BOUNDS.fit_rms_mm:g} / {BOUNDS.fit_max_mm:g} mm), "
        f"worst at {f.worst_s:.3g} s, {f.worst_frac:.0%} along the path{dmp}"
    )


def growth_line(sc: SkillCase, named: bool) -> str:
    g = sc.growth
    head = f"- Growth{f' (`{sc.case}`)' if named else ''}: "
    used, final = f"{g.session} of at most {g.cap} increments", f"{g.criterion.symbol} {g.value(g.final)}"
    if g.reached is None:
        return head + f"grew {used} (no tolerance: `idmp.tol` is null); {final}"
    if g.reached:
        return head + f"reached its tolerance — {final} < {g.value(g.tol)} after {used}"
    return head + f"stopped at its cap — {used}, {final}, tolerance {g.value(g.tol)} not reached"


def run_line(ex: Execution, named: bool) -> str:
    e = ex.entry
    head = f"- Execution (`{ex.name}`{f', `{e.case}`' if named else ''}): "
    if BOUNDS.left_envelope(ex):
        first = "" if ex.outside is None else f", first at {ex.outside[0]:.3g} s"
        promise = "" if ex.envelope is None else f" (inside it: {ex.envelope})"
        head += (
            f"**left its envelope**{promise} — {ex.get('envelope_violations'):.0f} violation(s), "
            f"{ex.get('violation_s'):.3g} s outside{first}, peak {ex.get('envelope_max_frac'):.3g} × the "
            "bound; "
        )
    else:
        head += "inside its envelope, " if ex.envelope is None else f"inside its envelope ({ex.envelope}), "
    track, raw = f"tracking RMSE {mm(ex.tracking_mm)}", f"raw plan: {mm(ex.get('plan_rmse_m') * MM)}"
    poor = BOUNDS.tracking_poor(ex)
    track = f"**{track}** (bound {BOUNDS.tracking_rmse_mm:g} mm; {raw})" if poor else f"{track} ({raw})"
    tail = "" if ex.completed else (", **diverged**" if e.diverged else ", **stopped early**")
    if e.time_scale != 1.0:
        tail += f", executed {e.time_scale:.3g}× slower than planned (torque limit)"
    return head + track + tail


def verdict(cases: Sequence[SkillCase], runs_: Sequence[Execution], cfg: StageConfig, plan: Plan) -> str:
    """The verdict block: poor findings first, each with what to change, then the good ones."""
    named = len(cases) > 1
    lines = ["## Verdict", ""]
    ordered = sorted(cases, key=lambda sc: BOUNDS.fit_good(sc.idmp))
    for sc in ordered[:MAX_VERDICT_LINES]:
        lines += [fit_line(sc, named), *fit_advice(sc, cfg), growth_line(sc, named)]
    if len(cases) > MAX_VERDICT_LINES:
        poor = sum(not BOUNDS.fit_good(sc.idmp) for sc in ordered[MAX_VERDICT_LINES:])
        lines.append(f"- ... {len(cases) - MAX_VERDICT_LINES} more skills ({poor} poor): see *Fit*")
    if not runs_:
        lines.append("- Execution: not simulated (`sim.enabled=false`, or `sim.cases` selected none)")
    named_runs = len({ex.entry.case for ex in runs_}) > 1
    # every violation comes first
    shown = sorted(runs_, key=lambda ex: (not BOUNDS.left_envelope(ex), BOUNDS.run_good(ex)))
    for ex in shown[:MAX_VERDICT_LINES]:
        lines += [run_line(ex, named_runs), *run_advice(ex, cfg)]
    if rest := shown[MAX_VERDICT_LINES:]:
        outside = sum(BOUNDS.left_envelope(ex) for ex in rest)
        lines.append(f"- ... {len(rest)} more runs ({outside} outside their envelope): see *Execution*")
    if plan.grows_stored_skill and any("What to change" in line for line in lines):
        lines.append(
            f"- This session grows the stored skill `{plan.skill}`, which keeps its `dmp`, `idmp` and "
            "controller gains: the `dmp.*`, `idmp.*` and `controller.*` changes above take effect in a new "
            "skill (`skill=NEW`)"
        )
    return "\n".join(lines)
