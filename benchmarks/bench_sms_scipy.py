"""Benchmark: the suspended monorail train (R = 100 m) as one numpy function under scipy (issue 5).

``sms_curve_r100_normal_30kmh``: two normally loaded cars, IWTCM tyres, the curved line reduced
to 65 modes. The model is built and put in static equilibrium exactly as in
``benchmarks/bench_sms.py`` (:func:`vbi.diagram.build_coupled_model`,
:func:`vbi.simulate.static_equilibrium`, then the travel velocity), which gives the initial
state ``x0``. The same coupled right-hand side is then assembled as ONE Python function
``f(t, x) -> xdot`` (:class:`CoupledRHS`) that does not go through the Systems framework's
ports, contexts of a Diagram or cache entries:

* **vehicle**: the train's ``MultibodyPlant`` used as a multibody *library* on a private plant
  context (``SetPositionsAndVelocities``; nothing connected, no input port evaluated):
  ``M(q)`` from ``CalcMassMatrix``, ``C(q, v) v`` from ``CalcBiasTerm``, and the generalized
  forces of all the plant's force elements from ``CalcForceElementsContribution`` +
  ``CalcGeneralizedForces`` (Drake's gravity field is a force element, so this includes gravity
  (``CalcGravityGeneralizedForces`` is therefore *not* added again), the air-spring joint
  springs, the hanger, rubber-block and coupler bushings, the traction rods and anti-roll
  dampers, and the joints' viscous damping: bolster chains, centre pins). Then
  ``vdot = M^-1 (tau_elements + tau_tyres - C v)`` by a Cholesky solve in numpy (scipy) and
  ``qdot = v`` (all joints are prismatic or revolute: checked). These multibody terms are
  Drake's compiled code, called from Python: the function is "numpy plus the plant as a
  library", not a pure-numpy rewrite of the multibody dynamics. ``--plant-route plant``
  replaces this by the plant's own ``CalcTimeDerivatives`` on the same private context with
  its ``applied_generalized_force`` input fixed to the tyre forces (the Diagram-free fallback:
  Drake's articulated-body forward dynamics).
* **tyres**: the contact object's numpy methods ``TyreTrackContact.kinematics(x, t)`` and
  ``.forces(kin, deck=..., time_s=..., speed_mps=..., start_m=...)`` (the IWTCM radial laws,
  the FIALA slip forces of the driving tyres, the track irregularity, the deck motion at the
  contacts, the prescribed-speed servo on the lead car body (the train's only speed control)
  and ``J^T F`` through the carriers' Jacobians). The wheel-spin input is not connected in the
  Diagram (free rolling), so none is passed.
* **bridge**: ``q'' = Phi^T F / m - 2 zeta omega q' - omega^2 q`` from the modal model's
  frequencies, modal masses and damping ratios, with the vertical, lateral and torsional mode
  shapes evaluated at the tyres' arc lengths (the cubic-Hermite table of
  :mod:`vbi.systems.modal_bridge` when the module has one, the same evaluation as the Diagram's
  bridge, else :meth:`TabulatedModeShapes.evaluate` of all directions stacked; which one is
  printed), the deck kinematics ``[Phi q, Phi q' + s' Phi' q]`` fed to the tyres and the deck
  loads ``F_v, F_l, M_t`` fed back.

The Diagram's other systems hold no state and add no force: the car-body accelerometers and
the log sinks are evaluated at the output samples only (the inventory is printed).

Printed:

1. the number of continuous states (per system) and the map of the Diagram's state vector to
   ``f``'s order ``[plant q, plant v, bridge q, bridge q']``;
2. the equality check: ``f(t, x)`` against the Diagram's ``CalcTimeDerivatives`` at ``x0`` and
   at perturbed states and times (max |difference| / max |Diagram value| per block; ~1e-12);
3. microseconds per derivative: the whole Diagram and ``f`` (both routes), each with a new
   state and time per call, min of ``--repeats`` repeats of ``--calls`` calls, with a split of
   ``f``;
4. runs of ``--duration`` simulated seconds from ``x0``: Drake's RK3 at 2 ms through a
   ``Simulator`` (as :func:`vbi.simulate.run` sets it up, with the Diagram's logging at 250 Hz,
   without its divergence monitor), a fixed-step RK3 in numpy on ``f`` with Drake's tableau
   (c = 0, 1/2, 1; a31 = -1, a32 = 2; b = 1/6, 2/3, 1/6), and ``scipy.integrate.solve_ivp``
   with ``--methods`` (default RK45, Radau, LSODA; ``--rtol 1e-6``, ``--atol 1e-6``: 1 um,
   1 um/s, 1e-6 of modal coordinates of order 0.1; explicit methods stopped after ``--cap``,
   implicit ones after ``--radau-cap`` wall seconds): wall time, evaluations of the right-hand
   side (for the implicit methods with their finite-difference Jacobians), steps, real-time
   factor (wall / simulated time), the ratio of Drake's real-time factor to each, and the final
   state's difference from Drake's (the numpy RK3 must agree to roundoff) and from a reference
   (numpy RK3 at ``--reference-step``, default 0.25 ms; 0 skips it);
5. the ratios Drake / f of microseconds per derivative and of real-time factors.

Run: ``python benchmarks/bench_sms_scipy.py [--duration 1] [--calls 300] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import scipy.linalg
from pydrake.multibody.tree import JointIndex, MultibodyForces
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from scipy.integrate import solve_ivp

from bridges.modal_model import TabulatedModeShapes
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario
from vbi.simulate import static_equilibrium

EXAMPLES = Path(__file__).resolve().parents[1] / "vbi" / "examples"
NAME = "sms_curve_r100_normal_30kmh"
DIRECTIONS = ("vertical", "lateral", "torsion")
BLOCKS = ("plant q", "plant v", "bridge q", "bridge q'")


class CoupledRHS:
    """The coupled right-hand side ``f(t, x)`` of a multibody-vehicle model as one function.

    ``x`` is ordered ``[plant q, plant v, bridge q, bridge q']``; :attr:`index` maps it to the
    Diagram's state vector (``x = x_diagram[index]``).

    Parameters
    ----------
    model : CoupledModel
        From :func:`vbi.diagram.build_coupled_model` (a multibody vehicle: ``sms_train``).
    root_context : Context
        The Diagram context after the static solution (gives the travel parameters).
    plant_route : str
        ``"mass_matrix"`` (``M``, ``C v``, force elements, Cholesky solve) or ``"plant"`` (the
        plant's own ``CalcTimeDerivatives`` on a private context, tyre forces fixed on its
        ``applied_generalized_force`` input).
    """

    def __init__(self, model, root_context, plant_route: str = "mass_matrix") -> None:
        if plant_route not in ("mass_matrix", "plant"):
            raise ValueError(f"plant_route = {plant_route!r}: use 'mass_matrix' or 'plant'")
        self.route = plant_route
        diagram, plant, contact, bridge = model.diagram, model.vehicle, model.contact, model.bridge
        self.plant, self.contact, self.bridge = plant, contact, bridge
        cctx = contact.GetMyContextFromRoot(root_context)
        bctx = bridge.GetMyContextFromRoot(root_context)
        if contact.wheel_spin_port.HasValue(cctx):
            raise NotImplementedError("a connected wheel_spin input is not assembled here")
        if bridge.deck_forces_port.HasValue(bctx) or not bridge.deck_loads_3d_port.HasValue(bctx):
            raise NotImplementedError("only the 3D bridge wiring (deck_loads_3d) is assembled")
        self.speed_mps, self.start_m = contact.travel_values(cctx)
        self.check_inventory(model, root_context)
        # state map: the Diagram's state set to 0, 1, 2, ... and read back per subsystem
        probe = diagram.CreateDefaultContext()
        probe.SetContinuousState(np.arange(probe.num_continuous_states(), dtype=float))
        parts = [
            s.GetMyContextFromRoot(probe).get_continuous_state_vector().CopyToVector()
            for s in (plant, bridge)
        ]
        self.index = np.concatenate(parts).astype(int)
        if not np.array_equal(np.sort(self.index), np.arange(self.index.size)):
            raise RuntimeError("the plant and the bridge do not hold the whole Diagram state")
        self.nq, self.nv = plant.num_positions(), plant.num_velocities()
        self.nx_plant = self.nq + self.nv
        for i in range(plant.num_joints()):
            kind = plant.get_joint(JointIndex(i)).type_name()
            if kind not in ("prismatic", "revolute", "weld"):
                raise NotImplementedError(f"joint type {kind!r}: qdot = v would not hold")
        # plant as a library on its own context
        self.pctx = plant.CreateDefaultContext()
        self.forces = MultibodyForces(plant)
        self.tau_port = plant.get_applied_generalized_force_input_port()
        self.tau_port.FixValue(self.pctx, np.zeros(self.nv))
        self.plant_derivs = plant.AllocateTimeDerivatives()
        # bridge: modal matrices and shapes
        modal = model.modal_model
        self.n_modes = modal.n_modes
        self.inv_mass = 1.0 / modal.modal_masses_kg
        self.stiff = modal.omegas**2
        self.damp = 2.0 * modal.damping_ratios * modal.omegas
        self.nt = contact.n_tyres
        self.directions = tuple(bridge.directions)
        shapes = [getattr(modal, d) for d in self.directions]
        same_grid = all(isinstance(s, TabulatedModeShapes) for s in shapes) and all(
            np.array_equal(s.s_m, shapes[0].s_m) and s.taper_m == shapes[0].taper_m for s in shapes
        )
        self.stacked = (
            TabulatedModeShapes(
                shapes[0].s_m,
                np.hstack([s.values for s in shapes]),
                np.hstack([s.slopes for s in shapes]),
                shapes[0].taper_m,
            )
            if same_grid
            else None
        )
        self.shapes = shapes
        self.rows = [DIRECTIONS.index(d) for d in self.directions]
        self.table = self._bridge_table(modal)
        self.shape_source = (
            "HermiteShapeTable of vbi.systems.modal_bridge (the bridge's own evaluator)"
            if self.table is not None
            else "TabulatedModeShapes.evaluate (all directions stacked)"
        )
        self.n_calls = 0

    def _bridge_table(self, modal):
        """The bridge module's shape table for rows [vertical; lateral; torsion], if it has
        one (the same evaluation as the Diagram's bridge), else ``None``."""
        try:
            from vbi.systems.modal_bridge import HermiteShapeTable
        except ImportError:
            return None
        try:
            table = HermiteShapeTable.from_shapes(
                tuple(getattr(modal, d) if d in self.directions else None for d in DIRECTIONS)
            )
            if table is None:
                return None
            s = np.linspace(-5.0, modal.length_m + 5.0, self.nt)
            out = np.asarray(table.evaluate(s, np.ones(self.nt)))
        except (AttributeError, TypeError, ValueError):
            return None
        return table if out.shape == (2, 3 * self.nt, self.n_modes) else None

    @staticmethod
    def check_inventory(model, root_context) -> list[tuple[str, int, str]]:
        """Every system of the Diagram, its continuous states and its part in ``f``."""
        in_f = {
            model.vehicle.get_name(): "in f: plant as a library (M, C v, force elements)",
            model.contact.get_name(): "in f: kinematics() + forces() (tyres, servo, J^T F)",
            model.bridge.get_name(): "in f: modal ODE in numpy, shapes at the tyres",
        }
        rows = []
        for system in model.diagram.GetSystems():
            name = system.get_name()
            n = system.GetMyContextFromRoot(root_context).num_continuous_states()
            if name in in_f:
                rows.append((name, n, in_f[name]))
            elif n:
                raise NotImplementedError(f"system {name!r} has {n} states not assembled in f")
            else:
                rows.append((name, 0, "output samples only (no state, no force on the path)"))
        return rows

    # ------------------------------------------------------------------ state order
    def from_diagram(self, x_diagram: np.ndarray) -> np.ndarray:
        return np.asarray(x_diagram)[self.index]

    def to_diagram(self, x: np.ndarray) -> np.ndarray:
        out = np.empty_like(x)
        out[self.index] = x
        return out

    # ------------------------------------------------------------------ the pieces
    def shapes_at(self, s: np.ndarray, s_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(Phi, s' Phi')`` (3 nt, n) at the tyres, rows [vertical; lateral; torsion]."""
        if self.table is not None:
            both = self.table.evaluate(s, s_dot)
            return both[0], both[1]
        nt, n = self.nt, self.n_modes
        phi3 = np.zeros((3 * nt, n))
        conv3 = np.zeros((3 * nt, n))
        if self.stacked is not None:
            phi, dphi = self.stacked.evaluate(s)
            dphi *= s_dot[:, None]
            for j, row in enumerate(self.rows):
                phi3[row * nt : (row + 1) * nt] = phi[:, j * n : (j + 1) * n]
                conv3[row * nt : (row + 1) * nt] = dphi[:, j * n : (j + 1) * n]
        else:
            for shape, row in zip(self.shapes, self.rows, strict=True):
                phi, dphi = shape.evaluate(s)
                phi3[row * nt : (row + 1) * nt] = phi
                conv3[row * nt : (row + 1) * nt] = dphi * s_dot[:, None]
        return phi3, conv3

    def plant_vdot(self, xp: np.ndarray, tau_tyres: np.ndarray) -> np.ndarray:
        """Generalized accelerations of the plant at its state ``xp`` under ``tau_tyres``."""
        plant, ctx = self.plant, self.pctx
        plant.SetPositionsAndVelocities(ctx, xp)
        if self.route == "plant":
            self.tau_port.FixValue(ctx, tau_tyres)
            plant.CalcTimeDerivatives(ctx, self.plant_derivs)
            return self.plant_derivs.get_generalized_velocity().CopyToVector()
        mass = plant.CalcMassMatrix(ctx)
        bias = plant.CalcBiasTerm(ctx)
        plant.CalcForceElementsContribution(ctx, self.forces)
        tau = plant.CalcGeneralizedForces(ctx, self.forces)
        tau += tau_tyres
        tau -= bias
        return scipy.linalg.cho_solve(
            scipy.linalg.cho_factor(mass, check_finite=False), tau, check_finite=False
        )

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        self.n_calls += 1
        nxp, n = self.nx_plant, self.n_modes
        xp = x[:nxp]
        qb, qbd = x[nxp : nxp + n], x[nxp + n :]
        kin = self.contact.kinematics(xp, t)
        phi3, conv3 = self.shapes_at(kin.s, kin.s_dot)
        deck = np.concatenate([phi3 @ qb, phi3 @ qbd + conv3 @ qb])
        res = self.contact.forces(
            kin, deck=deck, time_s=t, speed_mps=self.speed_mps, start_m=self.start_m
        )
        vdot = self.plant_vdot(xp, res.generalized_forces)
        modal_force = res.deck_loads.ravel() @ phi3
        qbdd = modal_force * self.inv_mass - self.stiff * qb - self.damp * qbd
        return np.concatenate([xp[self.nq :], vdot, qbd, qbdd])

    def timed_call(self, t: float, x: np.ndarray, acc: np.ndarray) -> np.ndarray:
        """:meth:`__call__` with the wall time of its stages added to ``acc`` (5,) [s]."""
        clock = time.perf_counter
        t0 = clock()
        nxp, n = self.nx_plant, self.n_modes
        xp = x[:nxp]
        qb, qbd = x[nxp : nxp + n], x[nxp + n :]
        kin = self.contact.kinematics(xp, t)
        t1 = clock()
        phi3, conv3 = self.shapes_at(kin.s, kin.s_dot)
        deck = np.concatenate([phi3 @ qb, phi3 @ qbd + conv3 @ qb])
        t2 = clock()
        res = self.contact.forces(
            kin, deck=deck, time_s=t, speed_mps=self.speed_mps, start_m=self.start_m
        )
        t3 = clock()
        vdot = self.plant_vdot(xp, res.generalized_forces)
        t4 = clock()
        modal_force = res.deck_loads.ravel() @ phi3
        qbdd = modal_force * self.inv_mass - self.stiff * qb - self.damp * qbd
        out = np.concatenate([xp[self.nq :], vdot, qbd, qbdd])
        t5 = clock()
        acc += (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)
        return out

    def split_us(self, t: float, x: np.ndarray, n_calls: int, repeats: int) -> dict[str, float]:
        """Microseconds of each stage of ``f`` inside ``f`` (new state and time each call; the
        repeat of least total)."""
        x = x.copy()
        if not np.array_equal(self.timed_call(t, x, np.zeros(5)), self(t, x)):
            raise RuntimeError("timed_call and __call__ differ")
        best = None
        for _ in range(repeats):
            acc = np.zeros(5)
            for k in range(n_calls):
                x[0] += 1e-15
                self.timed_call(t + 1e-9 * k, x, acc)
            if best is None or acc.sum() < best.sum():
                best = acc
        names = (
            "tyre kinematics (contact.kinematics)",
            "bridge shapes at the tyres, deck kinematics",
            "tyre forces (contact.forces)",
            f"plant accelerations ({self.route} route)",
            "bridge modal ODE, state derivative vector",
        )
        return dict(zip(names, best / n_calls * 1e6, strict=True))


def best_us(fn, n_calls: int, repeats: int) -> float:
    """Min over ``repeats`` of the mean microseconds of ``n_calls`` calls of ``fn``."""
    fn()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n_calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / n_calls * 1e6)
    return best


def block_differences(rhs: CoupledRHS, a: np.ndarray, ref: np.ndarray) -> list[float]:
    """max |a - ref| / max |ref| over each block of ``f``'s state order (0 if ``ref`` is 0)."""
    nq, nv, n = rhs.nq, rhs.nv, rhs.n_modes
    edges = np.cumsum([0, nq, nv, n, n])
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        scale = np.max(np.abs(ref[lo:hi]))
        diff = np.max(np.abs(a[lo:hi] - ref[lo:hi]))
        out.append(float(diff / scale) if scale > 0 else float(diff))
    return out


def diagram_derivative(model, ctx, t: float, x_diagram: np.ndarray) -> np.ndarray:
    ctx.SetTime(t)
    ctx.SetContinuousState(x_diagram)
    deriv = model.diagram.AllocateTimeDerivatives()
    model.diagram.CalcTimeDerivatives(ctx, deriv)
    return deriv.CopyToVector()


def perturbed_states(rhs: CoupledRHS, x0: np.ndarray, seed: int = 5):
    """``(label, t, x)`` at x0 and at a few perturbed states and times (``f``'s order)."""
    rng = np.random.default_rng(seed)
    nq, nv, n = rhs.nq, rhs.nv, rhs.n_modes
    qb_scale = max(np.max(np.abs(x0[nq + nv : nq + nv + n])), 1e-6)
    scales = np.concatenate(
        [np.full(nq, 1e-4), np.full(nv, 1e-2), np.full(n, 0.1 * qb_scale), np.full(n, qb_scale)]
    )
    cases = [("x0", 0.0, x0.copy())]
    for k, t in enumerate((0.013, 0.05, 0.2)):
        cases.append((f"perturbed #{k + 1}", t, x0 + scales * rng.standard_normal(x0.size)))
    return cases


def equality_check(model, rhs: CoupledRHS, cases, ctx) -> float:
    worst = 0.0
    for label, t, x in cases:
        ref = rhs.from_diagram(diagram_derivative(model, ctx, t, rhs.to_diagram(x)))
        d = block_differences(rhs, rhs(t, x), ref)
        worst = max(worst, *d)
        parts = ", ".join(f"{b} {v:.1e}" for b, v in zip(BLOCKS, d, strict=True))
        print(f"    {label:13s} t = {t:5.3f} s: {parts}")
    return worst


# ---------------------------------------------------------------------- integrations
class WallCap(Exception):
    """Raised from inside the right-hand side when an integration exceeds its wall-time cap."""


def rk3_fixed(f, t_end: float, x0: np.ndarray, h: float) -> tuple[np.ndarray, int]:
    """Fixed-step RK3 with Drake's ``RungeKutta3Integrator`` tableau; returns (x, steps)."""
    n_steps = int(round(t_end / h))
    x = x0.copy()
    t = 0.0
    for _ in range(n_steps):
        k1 = f(t, x)
        k2 = f(t + 0.5 * h, x + (0.5 * h) * k1)
        k3 = f(t + h, x + h * (2.0 * k2 - k1))
        x = x + (h / 6.0) * (k1 + 4.0 * k2 + k3)
        t += h
    return x, n_steps


def drake_rk3(model, ctx0, t_end: float) -> dict:
    """Drake's run as :func:`vbi.simulate.run` does it (Simulator, RK3 fixed step, logging)."""
    sim = model.scenario.simulation
    ctx = model.diagram.CreateDefaultContext()
    ctx.SetTimeStateAndParametersFrom(ctx0)
    ctx.SetTime(0.0)
    simulator = Simulator(model.diagram, ctx)
    integ = ResetIntegratorFromFlags(simulator, sim.integrator, sim.time_step_s)
    integ.set_fixed_step_mode(True)
    simulator.Initialize()
    t0 = time.perf_counter()
    simulator.AdvanceTo(t_end)
    wall = time.perf_counter() - t0
    return dict(
        wall=wall,
        evals=integ.get_num_derivative_evaluations(),
        steps=integ.get_num_steps_taken(),
        x=ctx.get_continuous_state_vector().CopyToVector(),
        t=ctx.get_time(),
    )


def capped(f, cap_s: float):
    """``f`` counting its calls and raising :class:`WallCap` after ``cap_s`` wall seconds."""
    state = {"calls": 0, "t": 0.0, "start": time.perf_counter()}

    def g(t, x):
        state["calls"] += 1
        state["t"] = max(state["t"], t)
        if time.perf_counter() - state["start"] > cap_s:
            raise WallCap
        return f(t, x)

    return g, state


def run_solve_ivp(f, method: str, t_end: float, x0, rtol: float, atol, cap_s: float) -> dict:
    g, state = capped(f, cap_s)
    t0 = time.perf_counter()
    try:
        sol = solve_ivp(g, (0.0, t_end), x0, method=method, rtol=rtol, atol=atol)
    except WallCap:
        wall = time.perf_counter() - t0
        return dict(wall=wall, evals=state["calls"], done=False, t=state["t"], x=None, steps=None)
    wall = time.perf_counter() - t0
    ok = sol.status == 0
    return dict(
        wall=wall,
        evals=state["calls"],
        done=ok,
        t=float(sol.t[-1]),
        x=sol.y[:, -1] if ok else None,
        steps=sol.t.size - 1,
        njev=getattr(sol, "njev", 0),
        message=sol.message,
    )


# ---------------------------------------------------------------------- the benchmark
def inventory_lines(model, ctx) -> list[str]:
    """The Diagram's systems (log sinks on one line) with their states and part in ``f``."""
    rows = CoupledRHS.check_inventory(model, ctx)
    sinks = [r for r in rows if "VectorLogSink" in r[0]]
    lines = [f"    {r[0]:24s} {r[1]:4d} states  {r[2]}" for r in rows if r not in sinks]
    if sinks:
        lines.append(f"    {f'{len(sinks)} VectorLogSinks':24s}    0 states  {sinks[0][2]}")
    return lines


def bench(args) -> None:
    scenario = load_scenario(EXAMPLES / f"{NAME}.toml").replace(
        **{"simulation.duration_s": args.duration}
    )
    model = build_coupled_model(scenario)
    diagram = model.diagram
    ctx = diagram.CreateDefaultContext()
    t0 = time.perf_counter()
    newton = static_equilibrium(model, ctx)
    model.motion.start(ctx)
    t_static = time.perf_counter() - t0
    x0_diagram = ctx.get_continuous_state_vector().CopyToVector()
    f = CoupledRHS(model, ctx, "mass_matrix")
    f_plant = CoupledRHS(model, ctx, "plant")
    rhs = f if args.plant_route == "mass_matrix" else f_plant
    x0 = f.from_diagram(x0_diagram)
    sc = scenario
    h = sc.simulation.time_step_s
    print(f"== {sc.name}: {sc.vehicle.parameters.get('n_cars', '?')} cars, "
          f"{sc.bridge.n_modes} bridge modes, {f.nt} tyres ({sc.contact.tyre_model}), "
          f"{sc.simulation.integrator} at {h * 1e3:g} ms")  # fmt: skip
    print(f"  static equilibrium: {newton} Newton iterations, {t_static:.1f} s")
    print(f"  continuous states {x0.size}: plant q {f.nq} + v {f.nv}, bridge q {f.n_modes} + "
          f"q' {f.n_modes}")  # fmt: skip
    print(f"  f's order [plant q, v | bridge q, q'] at Diagram indices "
          f"{f.index[0]}..{f.index[f.nx_plant - 1]} | {f.index[f.nx_plant]}..{f.index[-1]} "
          f"(read back from a Diagram state 0, 1, 2, ...)")  # fmt: skip
    print(f"  bridge mode shapes at the tyres in f: {f.shape_source}")
    print("  Diagram systems:")
    for line in inventory_lines(model, ctx):
        print(line)

    # 1. equality with the Diagram
    work = diagram.CreateDefaultContext()
    work.SetTimeStateAndParametersFrom(ctx)
    cases = perturbed_states(f, x0)
    print("  f(t, x) vs Diagram CalcTimeDerivatives, max |diff| / max |Diagram| per block:")
    print("   mass-matrix route (M, C v, force elements, Cholesky):")
    worst = equality_check(model, f, cases, work)
    print("   plant route (plant CalcTimeDerivatives, tyre forces on its input):")
    worst_plant = equality_check(model, f_plant, cases, work)
    print(f"  max relative difference: mass-matrix route {worst:.1e}, plant route "
          f"{worst_plant:.1e}")  # fmt: skip

    # 2. microseconds per derivative, new state and time each call
    n_calls, repeats = args.calls, args.repeats
    t_mid = 0.5 * args.duration
    xd = x0_diagram.copy()
    deriv = diagram.AllocateTimeDerivatives()
    clock = [t_mid]

    def whole():
        clock[0] += 1e-9
        xd[0] += 1e-15
        work.SetTime(clock[0])
        work.SetContinuousState(xd)
        diagram.CalcTimeDerivatives(work, deriv)

    xf = x0.copy()

    def one(fun):
        def call():
            clock[0] += 1e-9
            xf[0] += 1e-15
            fun(clock[0], xf)

        return call

    us_drake = best_us(whole, n_calls, repeats)
    us_f = best_us(one(f), n_calls, repeats)
    us_fp = best_us(one(f_plant), n_calls, repeats)
    us_rhs = us_f if rhs is f else us_fp
    print(f"  microseconds per derivative (new state and time each call; min of {repeats} x "
          f"{n_calls} calls):")  # fmt: skip
    print(f"    Diagram CalcTimeDerivatives                   {us_drake:8.1f} us")
    print(f"    f, mass-matrix route                          {us_f:8.1f} us  "
          f"(Drake / f {us_drake / us_f:.2f})")  # fmt: skip
    print(f"    f, plant route                                {us_fp:8.1f} us  "
          f"(Drake / f {us_drake / us_fp:.2f})")  # fmt: skip
    split = rhs.split_us(t_mid, x0, n_calls, repeats)
    print(f"   stages of f ({args.plant_route} route), timed inside f:")
    for name, us in split.items():
        print(f"    {name:45s} {us:8.1f} us")
    print(f"    {'sum':45s} {sum(split.values()):8.1f} us")

    # 3. runs
    t_end = args.duration
    print(
        f"  runs of {t_end:g} s from x0 (f: {args.plant_route} route); 'vs Drake' and "
        "'vs ref' are the final state's max |diff| / max |ref| over the four blocks:"
    )
    print("    method                            wall s   evals  steps  us/eval     RTF "
          "Drake/this  vs Drake   vs ref")  # fmt: skip
    dr = drake_rk3(model, ctx, t_end)
    rtf_drake = dr["wall"] / t_end
    x_drake = f.from_diagram(dr["x"])
    x_ref = None
    if args.reference_step > 0:
        t0 = time.perf_counter()
        x_ref, n_ref = rk3_fixed(rhs, t_end, x0, args.reference_step)
        t_ref = time.perf_counter() - t0

    def err(x_end, ref):
        if x_end is None or ref is None:
            return "n/a"
        return f"{max(block_differences(f, x_end, ref)):.1e}"

    def row(label, wall, evals, steps, x_end, drake=True):
        rtf = wall / t_end
        steps = "-" if steps is None else f"{steps:d}"
        us = wall / max(evals, 1) * 1e6
        print(f"    {label:32s} {wall:7.2f} {evals:7d} {steps:>6s} {us:8.1f} {rtf:7.3g} "
              f"{rtf_drake / rtf:9.2f}  {err(x_end, x_drake) if drake else '-':>8s} "
              f"{err(x_end, x_ref):>8s}")  # fmt: skip
        return rtf

    row(f"Drake RK3 {h * 1e3:g} ms (Simulator, logs)", dr["wall"], dr["evals"], dr["steps"],
        x_drake, drake=False)  # fmt: skip
    rhs.n_calls = 0
    t0 = time.perf_counter()
    x_rk3, steps = rk3_fixed(rhs, t_end, x0, h)
    wall = time.perf_counter() - t0
    rtf_rk3 = row(f"numpy RK3 {h * 1e3:g} ms on f", wall, rhs.n_calls, steps, x_rk3)
    d_rk3 = block_differences(f, x_rk3, x_drake)
    results = {}
    for method in args.methods:
        cap = args.cap if method in ("RK45", "RK23", "DOP853") else args.radau_cap
        r = run_solve_ivp(rhs, method, t_end, x0, args.rtol, args.atol, cap)
        results[method] = r
        label = f"solve_ivp {method}" + (f" ({r['njev']} Jacobians)" if r.get("njev") else "")
        if r["done"]:
            row(label, r["wall"], r["evals"], r["steps"], r["x"])
        else:
            why = r.get("message", f"wall cap {cap:g} s")
            print(f"    {label:32s} stopped ({why}) at t = {r['t']:.3g} s after "
                  f"{r['wall']:.1f} s, {r['evals']} evaluations "
                  f"(RTF > {r['wall'] / max(r['t'], 1e-9):.3g})")  # fmt: skip
    print(f"    (solve_ivp: rtol {args.rtol:g}, atol {args.atol:g}; Radau/BDF evaluations include "
          f"the finite-difference Jacobians, {x0.size} each)")  # fmt: skip
    if x_ref is not None:
        print(f"    (ref: numpy RK3 at {args.reference_step * 1e3:g} ms, {n_ref} steps, "
              f"{t_ref:.1f} s)")  # fmt: skip
    print(f"  Drake vs numpy RK3, final state (t = {dr['t']:g} s, {dr['steps']} vs {steps} steps), "
          "max |diff| / max |Drake| per block: "
          + ", ".join(f"{b} {v:.1e}" for b, v in zip(BLOCKS, d_rk3, strict=True)))  # fmt: skip
    ref = rhs.from_diagram(diagram_derivative(model, work, dr["t"], dr["x"]))
    d_end = max(block_differences(f, f(dr["t"], x_drake), ref))
    print(f"  f vs Diagram derivative at Drake's final state: {d_end:.1e}")
    print("  ratios Drake / f:")
    print(f"    microseconds per derivative                   {us_drake / us_rhs:6.2f}  "
          f"({us_drake:.0f} / {us_rhs:.0f} us)")  # fmt: skip
    print(f"    real-time factor, RK3 2 ms both               {rtf_drake / rtf_rk3:6.2f}  "
          f"({rtf_drake:.3g} / {rtf_rk3:.3g}; Drake's includes its 250 Hz logging)")  # fmt: skip
    for method, r in results.items():
        if r["done"]:
            rtf = r["wall"] / t_end
            print(f"    real-time factor, Drake RK3 / {method:15s} {rtf_drake / rtf:6.2f}  "
                  f"({rtf_drake:.3g} / {rtf:.3g})")  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated seconds of the runs")
    ap.add_argument("--calls", type=int, default=300, help="evaluations per timing repeat")
    ap.add_argument("--repeats", type=int, default=5, help="timing repeats (the min is printed)")
    ap.add_argument(
        "--plant-route",
        choices=("mass_matrix", "plant"),
        default="mass_matrix",
        help="how f gets the plant's accelerations (see the module docstring)",
    )
    ap.add_argument(
        "--methods",
        type=lambda s: s.split(","),
        default=["RK45", "Radau", "LSODA"],
        help="comma-separated solve_ivp methods (default RK45,Radau,LSODA)",
    )
    ap.add_argument("--rtol", type=float, default=1e-6, help="solve_ivp relative tolerance")
    ap.add_argument(
        "--atol",
        type=float,
        default=1e-6,
        help="solve_ivp absolute tolerance (m, rad, m/s, modal coordinates of order 0.1)",
    )
    ap.add_argument("--cap", type=float, default=300.0, help="wall cap [s] of explicit methods")
    ap.add_argument(
        "--radau-cap", type=float, default=180.0, help="wall cap [s] of the implicit methods"
    )
    ap.add_argument(
        "--reference-step",
        type=float,
        default=2.5e-4,
        help="step [s] of a numpy RK3 reference run for the accuracy column (0: none)",
    )
    args = ap.parse_args(argv)
    bench(args)


if __name__ == "__main__":
    main()
