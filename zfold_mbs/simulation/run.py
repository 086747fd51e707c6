"""Time-domain simulation: Exudyn structure + UVLM force element (paper Sec. II, Eq. 2-17).

The structure is the card's geometrically exact chain with Euler-parameter
nodes (``build_structure(flavour="ep")``: Exudyn's implicit
integrator converges with them, not with Lie-group nodes), built at the initial fold. Its stations are
numbered exactly as those of the Lie-group model that supplies the initial states
(same ``reference_geometry``; checked in the tests). The wing is a user of the
Exudyn plugin API (``zfold_mbs.plugin``): the card's surfaces are attached to the
nodes of this Euler-parameter system (``card_attachment``), the station poses and
rates come from the node states by the plugin's station map (``station_states``),
and the plugin's force element (``PluginForceElement.loads_at``: UVLM step,
pullback to the stations and to the nodes) and node loads (``NodeLoads``) carry
the loads; the predictor, damping, recorder and fold drive below are this module's.

Coupling scheme (staggered, loosely coupled). One ``SetPreStepUserFunction``
runs once per structural step n -> n+1. It reads the node states at t_n
(position, Euler parameters and their first and second rates), *predicts* them
to the load time ``t_n + tau`` by a second-order Taylor step
``c* = c + tau c' + tau^2/2 c''``, ``c*' = c' + tau c''`` (Euler parameters
renormalized), places the surface, advances the UVLM by one step and writes
the pulled-back node forces and moments with ``SetLoadParameter`` (one
``LoadForceVector`` and one ``LoadTorqueVector`` per node, global frame);
they stay constant over the step. Exudyn's generalized-alpha integrator
(Arnold-Bruels form) satisfies the equations of motion at t_{n+1}, so with
one structural step per aerodynamic step (``substeps = 1``) ``tau = dt``: the
loads are those of the predicted end-of-step state, a first-order-accurate
coupling whose lag error is O(dt^2) per step instead of the O(dt) of a plain
staggered scheme (measured in the cross-check, docs/simulation.md). With
``substeps = m`` the structure takes m steps of dt/m per aerodynamic step
and tau is the mid-time of the m load evaluations, ``dt (m + 1) / (2 m)``.

Time-step rule. The UVLM sheds one wake row per aerodynamic step, so the
wake row length is ``U dt_aero``; the default ``dt_aero = dx_w / U`` with
``dx_w = wake_spacing * chord`` of the card gives the wake of the linear
model (``wake_rows`` transported rows behind the quarter-row shed row).
``dt_struct = dt_aero / substeps``. Without air (``speed = 0``) ``dt`` must
be given. A fold manoeuvre substeps to ``dt_struct <= FOLD_DT`` (8 ms), or to
``FOLD_MAX_DT`` (11 ms) when the hinges turn by at most ``FOLD_STEP_ANGLE``
(0.3 deg) per step at the schedule's peak rate; a failed run of the longer
step is repeated with ``FOLD_DT`` (``Simulation.run``).

Integrator. Generalized-alpha with spectral radius ``rho_inf`` (default
0.8): second-order accurate, dissipation vanishing as (omega dt)^3 for
resolved modes, amplification -> rho_inf for unresolved ones; the exact
decay of a mode at omega dt is the spectral radius of the scheme's
amplification matrix (``generalized_alpha_amplification``), used as the
reference of the energy test. Newton: relative tolerance 1e-5 (1e-7 during a
fold manoeuvre, ``FOLD_RELATIVE_TOLERANCE``: its Newton error at 1e-5 is a
third of the time-step error of the histories), absolute 1e-5 (the residual's
round-off is ~2e-7 with the card's near-rigid axial stiffness, so tighter
absolute goals stall at these step sizes), modified
Newton with one Jacobian update per step (fastest measured), EigenSparse, no
adaptive step (a retried step would advance the UVLM twice); no solution files
are written.

Structural damping (``ModalDamping``, on by default at a fixed fold): the analyses' modal
damping C_s = M_s X diag(2 zeta omega) X^T M_s as the full-order force
-M Phi X diag(2 zeta omega) X^T Phi^T M v on the node tangent rates, applied with the loads
(explicit) on the reduced modes the step resolves (omega dt <= ``MODAL_DAMPING_OMEGA_DT``).

Initial states: rest; a linear-mode *velocity* (``InitialState.qdot`` or
``xdot``; a displacement start ``q`` is relaxed by a static solve first, see
``_relax_to``, and released with zero initial accelerations); or the nonlinear
static aeroelastic equilibrium (``_static_equilibrium``: steady wake <-> nonlinear
statics fixed point).

Folding. ``FoldSchedule`` (zfold_mbs.simulation.manoeuvre) either drives the hinges
kinematically (``fold_drive="prescribed"``: each hinge joint locks all six
axes, the free rotation follows ``fold_sign_k (phi(t) - phi_from)`` through
the joint's ``offsetUserFunction``; the schedule is then a constraint and is
held to the Newton tolerance under any load), or moves the offset of the
hinge spring (``"spring"``: the wing follows through its own hinge
stiffness; a spring-driven release is a schedule with a short ramp).

Outputs per recorded step (``SimulationResult.histories``): tip twist of
every component (y component of log(R0_tip^T R_tip), the rotation about the
tip's spanwise axis) [deg], total hinge angles (reference fold included)
[deg], global vertical tip displacement of every component [m], total lift
(full span: the mirror image included when the card has the symmetry plane)
[N], root bending moment of the half wing about the global x axis from the
clamp reaction [N m] (positive for upward lift).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii

from zfold_mbs.plugin.stations import _place
from zfold_mbs.plugin.attach import Attachment, NodeStates, station_states
from zfold_mbs.coupling.card_wing import card_attachment
from zfold_mbs.plugin.time_domain import NodeLoads, PluginForceElement
from zfold_mbs.structure.basis import StructuralModel, structural_model
from zfold_mbs.structure.beams import SECTION_TO_NODE
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError, SolverError
from zfold_mbs.simulation.manoeuvre import FoldSchedule, InitialState
from zfold_mbs.structure.builder import Structure, build_structure

__all__ = ["ModalDamping", "RunSettings", "Simulation", "SimulationResult", "generalized_alpha_amplification", "simulate"]

GRAVITY = 9.81  # m/s^2
FOLD_DT = 0.008  # s, largest structural step of a fold manoeuvre
FOLD_MAX_DT = 0.011  # s, ... of a slow one: hinges moving at most FOLD_STEP_ANGLE per step
FOLD_STEP_ANGLE = math.radians(0.3)  # rad, hinge rotation per structural step of a slow fold
FOLD_RELATIVE_TOLERANCE = 1e-7  # Newton relative tolerance of a fold manoeuvre (fixed fold: 1e-5)
RELAX_ABSOLUTE_TOLERANCE = 1e-6  # [N, N m] static Newton goal of a displacement start (_relax_to)
STATIC_RESIDUAL_MAX = 1e-4  # final Newton residual [N, N m] above which a static solve is repeated (_solve_static)
MODAL_DAMPING_OMEGA_DT = 1.0  # modal damping acts on the reduced modes with omega dt_struct <= this (ModalDamping)


def generalized_alpha_amplification(omega_dt: float, rho_inf: float) -> np.ndarray:
    """Amplification matrix (3, 3) of Arnold-Bruels generalized-alpha on q'' + omega^2 q = 0.

    State (q, h v, h^2 a_bar); parameters alpha_m = (2 rho - 1)/(rho + 1),
    alpha_f = rho/(rho + 1), gamma = 1/2 + alpha_f - alpha_m, beta = (gamma + 1/2)^2 / 4.
    """
    r = float(rho_inf)
    am, af = (2 * r - 1) / (r + 1), r / (r + 1)
    g = 0.5 + af - am
    b = 0.25 * (g + 0.5) ** 2
    W2 = omega_dt**2
    # unknowns at n+1: q, hv, h^2 a (true), h^2 abar. Equations (h^2 scaled):
    #  h^2 a + W2 q = 0
    #  (1-am) abar' + am abar = (1-af) a' + af a      (a = -W2 q at n)
    #  q' = q + hv + (1/2-b) abar + b abar'
    #  hv' = hv + (1-g) abar + g abar'
    A = np.zeros((4, 4))
    B = np.zeros((4, 3))
    # order of unknowns: q', hv', a', abar'
    A[0] = [W2, 0, 1, 0]
    A[1] = [0, 0, -(1 - af), (1 - am)]
    B[1] = [af * (-W2), 0, -am]
    A[2] = [1, 0, 0, -b]
    B[2] = [1, 1, 0.5 - b]
    A[3] = [0, 1, 0, -g]
    B[3] = [0, 1, 1 - g]
    X = np.linalg.solve(A, B)
    return X[[0, 1, 3]]


class ModalDamping:
    """The analyses' structural damping as node loads of the Euler-parameter structure.

    The linear model's damping (``zfold_mbs.structure.basis``) is
    C_s = M_s X diag(2 zeta omega) X^T M_s on the mass-normalized reduced modes X of the
    basis Phi (X^T M_s X = I, M_s = Phi^T M Phi). Its full-order counterpart on the
    Lie-group tangent coordinates (du global, dtheta node-local) is

        f = -B diag(2 zeta omega) B^T v,   B = M Phi X   (M: full-order mass matrix),

    whose projection Phi^T f = -C_s qdot for v = Phi qdot: a mode of the basis decays at
    zeta omega, as in the analyses. v is the node velocity in the same coordinates
    (global translational velocity, node-local angular velocity R^T omega); f is applied
    as the global node force f_u and the global moment R f_theta (R: current node
    rotation). Only the reduced modes the structural step resolves carry it
    (omega dt <= ``omega_dt_max``): the force is explicit (evaluated once per step at the
    predicted end-of-step velocity), which is accurate to O((omega dt)^2) in the decay rate
    (+0.9 % at omega dt = 0.2, tested) and stable while 2 zeta omega dt << 1. Above it the
    step does not resolve the mode; generalized alpha (rho_inf = 0.8) gives those modes a
    numerical damping ratio of 6e-4 at omega dt = 1, 3e-3 at 2 and 1.9e-2 at 6.5.

    Parameters
    ----------
    model : StructuralModel      Lie-group model of the card (basis, modes, full-order M)
    zeta : float                 modal damping ratio (card ``[damping] modal_ratio``)
    dt : float [s]               structural step
    omega_dt_max : float
    """

    def __init__(self, model: StructuralModel, zeta: float, dt: float, omega_dt_max: float = MODAL_DAMPING_OMEGA_DT):
        omega = 2.0 * np.pi * np.asarray(model.frequencies_hz, dtype=float)
        keep = omega * dt <= omega_dt_max
        self.zeta = float(zeta)
        self.omega = omega[keep]
        self.rates = 2.0 * self.zeta * self.omega                       # 2 zeta omega [1/s]
        B = model.full.M @ model.Phi @ model.modes[:, keep]              # (n_full, k)
        j = model.structure.ode2_index[:, None] + np.arange(6)[None, :]
        self.B = B[j]                                                    # (n_nodes, 6, k)
        self.n_modes = int(keep.sum())

    def loads(self, ns: NodeStates) -> tuple[np.ndarray, np.ndarray]:
        """Global node forces (n, 3) and moments (n, 3) of the node states ``ns``."""
        w_local = np.einsum("nji,nj->ni", ns.frames, ns.omegas)
        v = np.concatenate([ns.velocities, w_local], axis=1)            # (n, 6) tangent rates
        qdot = np.einsum("nck,nc->k", self.B, v)
        g = -np.einsum("nck,k->nc", self.B, self.rates * qdot)
        return g[:, :3], np.einsum("nij,nj->ni", ns.frames, g[:, 3:])


@dataclass(frozen=True)
class RunSettings:
    """One simulation run.

    Parameters
    ----------
    speed : float [m/s]          freestream speed U (0: no air)
    duration : float [s]         simulated time
    fold : FoldSchedule or None  None: fixed at the card's fold
    fold_drive : "prescribed" or "spring"
    alpha : float [rad]          angle of attack (freestream U (cos a, 0, sin a))
    gravity : bool               add g = 9.81 m/s^2 along -z
    initial : InitialState
    geometry : "auto", "linear" or "exact"  (auto: exact when folding, else linear; see aero_element)
    dt : float [s] or None       aerodynamic step (default dx_w / U); required without air
    substeps : int               structural steps per aerodynamic step
    rho_inf : float              generalized-alpha spectral radius
    modal_damping : bool         the analyses' structural damping: the card's ``[damping] modal_ratio``
                                  on the modes of the structural basis (:class:`ModalDamping`); applied
                                  with the loads (explicit, staggered). Fixed folds only
    structural_damping : float [1/s]  mass-proportional damping c: node force -c m v and moment
                                  -c I_p omega (zeta = c / (2 omega)); applied with the loads
                                  (explicit, staggered), for settling runs; adds to ``modal_damping``
    hinge_damping : float [N m s/rad]
    wake_rows : int or None      time-marching wake rows (default card wake_rows)
    record_every : int           record histories every n structural steps
    snapshot_every : float [s] or None   wake/wing snapshots for the animation
    predictor : bool             second-order prediction of the load-time state (module docstring)
    max_steps : int              structural steps a run may take; a longer one is refused up front
                                  (InputError naming the count: about 15 min at ~4 ms per step)
    """

    speed: float
    duration: float
    fold: FoldSchedule | None = None
    fold_drive: str = "prescribed"
    alpha: float = 0.0
    gravity: bool = False
    initial: InitialState = field(default_factory=InitialState)
    geometry: str = "auto"
    dt: float | None = None
    substeps: int = 1
    rho_inf: float = 0.8
    modal_damping: bool = True
    structural_damping: float = 0.0
    hinge_damping: float = 0.0
    wake_rows: int | None = None
    record_every: int = 1
    snapshot_every: float | None = None
    predictor: bool = True
    max_steps: int = 250_000

    def __post_init__(self):
        for key in ("speed", "duration", "alpha", "rho_inf", "structural_damping", "hinge_damping"):
            v = getattr(self, key)
            if not math.isfinite(v):
                raise InputError(f"{key}: must be finite, got {v}")
        if self.speed < 0:
            raise InputError(f"speed: must be >= 0 m/s, got {self.speed}")
        if self.duration <= 0:
            raise InputError(f"duration: must be > 0 s, got {self.duration}")
        if abs(self.alpha) > math.radians(20.0):
            raise InputError(f"alpha: |angle of attack| must be <= 20 deg, got {math.degrees(self.alpha):g} deg")
        if self.fold_drive not in ("prescribed", "spring"):
            raise InputError(f"fold_drive: must be 'prescribed' or 'spring', got {self.fold_drive!r}")
        if self.geometry not in ("auto", "linear", "exact"):
            raise InputError(f"geometry: must be 'auto', 'linear' or 'exact', got {self.geometry!r}")
        if self.dt is not None and not (math.isfinite(self.dt) and self.dt > 0):
            raise InputError(f"dt: must be > 0 s, got {self.dt}")
        if self.speed == 0 and self.dt is None:
            raise InputError("dt: needed when speed = 0 (no air sets no wake-row rule)")
        if not (0.0 <= self.rho_inf <= 1.0):
            raise InputError(f"rho_inf: must be in [0, 1], got {self.rho_inf}")
        for key in ("substeps", "record_every", "max_steps"):
            if getattr(self, key) < 1:
                raise InputError(f"{key}: must be >= 1, got {getattr(self, key)}")
        if self.structural_damping < 0 or self.hinge_damping < 0:
            raise InputError("structural_damping, hinge_damping: must be >= 0")



def step_plan(card: Card, s: RunSettings, fold: FoldSchedule,
              fold_max_dt: float = FOLD_MAX_DT) -> tuple[float, int, int]:
    """(dt_aero [s], structural substeps per aerodynamic step, structural steps of the run).

    dt_aero is ``settings.dt`` or the card's wake-row rule dx_w / U. Folding: the implicit
    integrator needs dt_struct <= FOLD_DT (measured on the baseline card: a 60 deg fold fails
    at 0.018 s and converges at 0.0108 s), so the structure substeps. A slow fold (hinges
    turning by at most FOLD_STEP_ANGLE per step) takes steps up to ``fold_max_dt``
    (FOLD_MAX_DT): there a second structural step changes the histories by less than the
    time-step error; in a faster fold the structural step error grows with the hinge rate
    (docs/simulation.md, "Accuracy of a fold run"). A stiffer or preloaded card may not
    converge at the longer step: ``Simulation.run`` repeats such a run with FOLD_DT.
    """
    def steps(x: float) -> int:
        return int(math.ceil(x - 1e-9))

    dt_aero = s.dt if s.dt is not None else card.grid.wake_spacing * card.components[0].chord / s.speed
    substeps = s.substeps
    if not fold.is_fixed:
        slow = max(steps(dt_aero / fold_max_dt), steps(fold.max_rate * dt_aero / FOLD_STEP_ANGLE))
        substeps = max(s.substeps, min(steps(dt_aero / FOLD_DT), slow))
    return dt_aero, substeps, steps(s.duration / (dt_aero / substeps))


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories and summary of a run.

    histories : dict[str, (n_rec,) ndarray]   columns (module docstring), first "t" [s]
    summary : dict                            real_time_factor, duration_s, wall_time_s, ...
    snapshots : list of dict                  t, surfaces (list of (nu+1, nv+1, 3) corners), wake grids
    final_positions, final_frames, final_velocities, final_omegas : end state of the beam stations
    """

    histories: dict
    summary: dict
    snapshots: list
    final_positions: np.ndarray
    final_frames: np.ndarray
    final_velocities: np.ndarray
    final_omegas: np.ndarray


def _quat_to_matrix(p: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of unit Euler parameters (n, 4), scalar first."""
    w, x, y, z = p.T
    R = np.empty((len(p), 3, 3))  # entries written in place (np.stack of nine columns cost 4x more)
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


_G_PATTERN = ((1, -1), (0, 1), (3, -1), (2, 1)), ((2, -1), (3, 1), (0, 1), (1, -1)), \
    ((3, -1), (2, -1), (1, 1), (0, 1))   # G[:, i, j] = sign * p[:, index]


def _G(p: np.ndarray) -> np.ndarray:
    """(n, 3, 4) global G matrices: omega_global = 2 G(p) p'.

    Rows (-p1, p0, -p3, p2), (-p2, p3, p0, -p1), (-p3, -p2, p1, p0)."""
    G = np.empty((len(p), 3, 4))
    for i, row in enumerate(_G_PATTERN):
        for j, (k, sg) in enumerate(row):
            G[:, i, j] = p[:, k] if sg > 0 else -p[:, k]
    return G


def _matrix_to_quat(R: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat().T
    return np.stack([w, x, y, z], -1)


def _log_y(R: np.ndarray) -> float:
    """y component of the rotation vector log(R) of a (3, 3) rotation (angle < pi).

    theta = atan2(|w| / 2, (tr R - 1) / 2) with w = vee(R - R^T) = 2 sin(theta) axis:
    accurate to round-off at small and large angles alike (no arccos)."""
    wx, wy, wz = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    s = 0.5 * math.sqrt(wx * wx + wy * wy + wz * wz)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    if s < 1e-300:
        return 0.0
    return 0.5 * wy * math.atan2(s, c) / s


class Simulation:
    """Build the coupled model of a card and run it (module docstring).

    Parameters
    ----------
    card : Card
        Configuration (offset; fold replaced by the schedule's initial fold).
    settings : RunSettings
    model : StructuralModel, optional
        Lie-group structural model at the initial fold (reused if given; it supplies
        the mode shapes and stiffness of the initial states). The surfaces ride on the
        Euler-parameter system ``structure`` (``attachment``, plugin API).
    fold_max_dt : float [s]
        Longest structural step of a slow fold (module docstring, "Time-step rule");
        ``FOLD_DT`` gives every fold the short step.
    """

    def __init__(self, card: Card, settings: RunSettings, model: StructuralModel | None = None,
                 fold_max_dt: float = FOLD_MAX_DT):
        s = settings
        self._args = (card, settings, model)
        self.fold_max_dt = float(fold_max_dt)
        fold = s.fold if s.fold is not None else FoldSchedule.fixed(card.configuration.fold)
        if s.fold is not None and fold.t_start + 0.0 > s.duration:
            raise InputError(f"fold schedule: starts at {fold.t_start} s, after the end of the run ({s.duration} s)")
        plan = step_plan(card, s, fold, self.fold_max_dt)   # before any building: refuse a run of hours
        n_steps = plan[2]
        if n_steps > s.max_steps:
            raise InputError(f"duration: {s.duration:g} s at speed {s.speed:g} m/s takes {n_steps:.3g} structural "
                             f"steps, more than max_steps = {s.max_steps} (--max-steps N allows it)")
        self.settings = s
        self.schedule = fold
        self.card = card.with_configuration(fold_deg=math.degrees(fold.phi_from))
        self.model = model if model is not None else structural_model(self.card)
        self.structure: Structure = build_structure(self.card, flavour="ep")
        st = self.structure
        geo = st.geometry
        if not (np.allclose(geo.r0, self.model.stations.r0, atol=1e-12)
                and np.array_equal(geo.component, self.model.stations.component)):
            raise InputError("structure: EP and Lie-group station ordering differ")
        self.attachment: Attachment = card_attachment(st)   # station i = node i = beam station i
        self._loads = NodeLoads(st.mbs, self.attachment.nodes)
        self.air = s.speed > 0
        self.dt_aero, self.substeps, self.n_steps = plan
        self.dt = self.dt_aero / self.substeps
        self.freestream = s.speed * np.array([math.cos(s.alpha), 0.0, math.sin(s.alpha)])
        geometry = s.geometry if s.geometry != "auto" else ("linear" if fold.is_fixed else "exact")
        self.geometry = geometry
        self.element = None
        if self.air:
            rows = s.wake_rows if s.wake_rows is not None else card.grid.wake_rows
            self.element = PluginForceElement(st.mbs, self.attachment, self.freestream, card.air.density,
                                              self.dt_aero, rows, geometry=geometry, substeps=self.substeps,
                                              predictor=s.predictor, record=False, loads=self._loads)
        self._setup_exudyn()

    # ------------------------------------------------------------------ model
    def _setup_exudyn(self) -> None:
        st, s, mbs = self.structure, self.settings, self.structure.mbs
        self._ref = np.array([np.asarray(mbs.GetNodeParameter(int(k), "referenceCoordinates")) for k in st.nodes])
        self._idx = st.ode2_index[:, None] + np.arange(7)[None, :]
        types = [mbs.GetObject(i)["objectType"] for i in range(mbs.systemData.NumberOfObjects())]
        if s.gravity:
            for i, t in enumerate(types):
                if t == "RigidBody":
                    mm = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=i))
                    mbs.AddLoad(eii.LoadMassProportional(markerNumber=mm, loadVector=[0.0, 0.0, -GRAVITY]))
        # mass-proportional damping (settling): node force -c m v, moment -c I_p w omega
        from zfold_mbs.structure.beams import lumped_mass_weights

        m_node, j_node = [], []
        for comp in self.card.components:
            w = lumped_mass_weights(self.card.grid.beam_elements, comp.length)
            m_node.append(comp.mass_per_length * w)
            j_node.append(comp.polar_inertia * w)
        self._node_mass = np.concatenate(m_node)
        self._node_inertia = np.concatenate(j_node)
        self._clamp = [i for i, t in enumerate(types) if t == "JointGeneric" and i not in st.hinge_joints][0]
        self._setup_modal_damping()
        for spring in st.hinge_springs:
            mbs.SetObjectParameter(spring, "damping", float(s.hinge_damping))
        signs = np.array([h.fold_sign for h in self.card.hinges], dtype=float)
        self._signs = signs
        sched = self.schedule
        # Exudyn's static solver runs its load steps over a pseudo-time 0..1 s and evaluates the
        # offset user functions there: the static solves of the initial state (_static_equilibrium,
        # _relax_to) must see the schedule at t = 0, not 1 s into the fold (it made the loaded
        # start a half-folded equilibrium that violated the drive at t = 0 by the fold at 1 s)
        self._dynamic = False
        if not sched.is_fixed:
            if s.fold_drive == "prescribed":
                # Exudyn calls the offsets in every Newton iteration of every hinge at the same t:
                # phi(t) and its rate are evaluated once per time (same values, fewer numpy calls)
                memo = {"t": None, "inc": 0.0, "rate": 0.0}

                def drive(t):
                    t = t if self._dynamic else 0.0
                    if memo["t"] != t:
                        memo.update(t=t, inc=float(sched.increment(t)), rate=float(sched.rate(t)))
                    return memo

                for h, joint in enumerate(st.hinge_joints):
                    sg = float(signs[h])

                    def offset(mbs_, t, item, par, sg=sg):
                        return [0.0, 0.0, 0.0, 0.0, sg * drive(t)["inc"], 0.0]

                    def offset_t(mbs_, t, item, par, sg=sg):
                        return [0.0, 0.0, 0.0, 0.0, sg * drive(t)["rate"], 0.0]

                    mbs.SetObjectParameter(joint, "constrainedAxes", [1] * 6)
                    mbs.SetObjectParameter(joint, "offsetUserFunction", offset)
                    mbs.SetObjectParameter(joint, "offsetUserFunction_t", offset_t)
        mbs.Assemble()
        self._set_initial_state()

    def _setup_modal_damping(self) -> None:
        """``self.modal_damping`` (:class:`ModalDamping` or None) and its summary record."""
        s, zeta = self.settings, float(self.card.damping.modal_ratio)
        self.modal_damping = None
        record = {"model": "none", "modal_ratio": zeta, "mass_proportional_per_s": s.structural_damping}
        if not s.modal_damping:
            record["reason"] = "switched off (modal_damping = False)"
        elif zeta == 0.0:
            record["reason"] = "card modal_ratio 0"
        elif not self.schedule.is_fixed:
            # the modes belong to one fold; a manoeuvre turns the outboard components away from them
            record["reason"] = "fold manoeuvre (the modes are those of a fixed fold)"
        else:
            md = ModalDamping(self.model, zeta, self.dt)
            self.modal_damping = md if md.n_modes else None
            record.update(model="modal" if md.n_modes else "none", modes=md.n_modes, of_modes=self.model.n_q,
                          basis=self.model.card.reduction.structural_basis,
                          omega_dt_max=MODAL_DAMPING_OMEGA_DT,
                          highest_damped_hz=float(md.omega.max() / (2 * np.pi)) if md.n_modes else None)
            if not md.n_modes:
                record["reason"] = f"no reduced mode with omega dt <= {MODAL_DAMPING_OMEGA_DT}"
        self.damping_record = record

    def _state_from_poses(self, positions, frames, du_dot=None, omega_global=None):
        st = self.structure
        quat = _matrix_to_quat(frames @ SECTION_TO_NODE)
        ref_q = self._ref[:, 3:7]
        flip = np.sign(np.einsum("ni,ni->n", quat, ref_q))
        quat = quat * np.where(flip == 0, 1.0, flip)[:, None]
        c = np.zeros(st.n_ode2)
        c[self._idx[:, :3]] = positions - self._ref[:, :3]
        c[self._idx[:, 3:]] = quat - ref_q
        c_t = np.zeros(st.n_ode2)
        if du_dot is not None:
            c_t[self._idx[:, :3]] = du_dot
            c_t[self._idx[:, 3:]] = 0.5 * np.einsum("nji,nj->ni", _G(quat), omega_global)
        return c, c_t

    def _set_initial_state(self) -> None:
        init = self.settings.initial
        mbs = self.structure.mbs
        if init.kind == "rest":
            return
        if init.kind == "static":
            self._static_equilibrium()
            c = np.asarray(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))
            mbs.systemData.SetODE2Coordinates(list(c), configuration=exu.ConfigurationType.Initial)
            mbs.systemData.SetODE2Coordinates_t(list(np.zeros_like(c)), configuration=exu.ConfigurationType.Initial)
            return
        q = np.asarray(init.q, dtype=float)
        if q.shape != (self.model.n_q,):
            raise InputError(f"initial state: q must have {self.model.n_q} entries, got {q.shape}")
        if np.any(q != 0.0):
            self._relax_to(q)
        c = np.asarray(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))
        c_t = np.zeros_like(c)
        if init.qdot is not None or init.xdot is not None:
            pos, frames, _, _ = self.node_state(c, c_t)
            if init.xdot is not None:
                x_t = np.asarray(init.xdot, dtype=float)
                if x_t.shape != (self.model.Phi.shape[0],):
                    raise InputError(f"initial state: xdot must have {self.model.Phi.shape[0]} entries, got {x_t.shape}")
            else:
                x_t = self.model.full_vector(np.asarray(init.qdot, dtype=float))
            j = self.model.structure.ode2_index[:, None] + np.arange(6)[None, :]
            # Lie tangent rates (du' global, node-local omega) -> global omega
            om = np.einsum("nij,nj->ni", frames @ SECTION_TO_NODE, x_t[j[:, 3:]])
            _, c_t = self._state_from_poses(pos, frames, x_t[j[:, :3]], om)
        mbs.systemData.SetODE2Coordinates(list(c), configuration=exu.ConfigurationType.Initial)
        mbs.systemData.SetODE2Coordinates_t(list(c_t), configuration=exu.ConfigurationType.Initial)
        self.initial_q = q

    def _static_settings(self) -> exu.SimulationSettings:
        ss = exu.SimulationSettings()
        ss.staticSolver.newton.relativeTolerance = 1e-8
        ss.staticSolver.newton.absoluteTolerance = 1e-9
        ss.staticSolver.numberOfLoadSteps = 2
        ss.staticSolver.verboseMode = 0
        ss.linearSolver.solverType = getattr(exu.LinearSolverType, self._linear_solver)
        ss.solution.file.write = False
        ss.show.computationTime = False
        ss.show.statistics = False
        return ss

    def _solve_static(self, mbs) -> None:
        """``mbs.SolveStatic`` (from the Initial configuration, loads ramped over two load steps),
        repeated with eight load steps if it stopped with a final Newton residual above
        ``STATIC_RESIDUAL_MAX``: Exudyn's relative criterion is taken from the first Newton
        residual, which a poor first step can inflate from 1e2 to 1e7, and then accepts a
        residual of 0.1 (measured; the initial accelerations of such a start are large and the
        first dynamic step diverges). Converged solves end at 1e-6 or below."""
        mbs.SolveStatic(self._static_settings())
        solver = mbs.sys.get("staticSolver") if isinstance(getattr(mbs, "sys", None), dict) else None
        if solver is not None and solver.conv.residual > STATIC_RESIDUAL_MAX:
            ss = self._static_settings()
            ss.staticSolver.numberOfLoadSteps = 8
            mbs.SolveStatic(ss)

    def _static_equilibrium(self, max_iterations: int = 20, tol: float = 1e-7) -> None:
        """Nonlinear static aeroelastic equilibrium (fixed point): march the wake to steady state
        at the current shape, apply its pulled-back loads (plus gravity), solve the nonlinear
        statics, repeat until the shape changes by less than ``tol`` [m]. Converges below the
        divergence speed (the aeroelastic stiffness U^2 D1 N_q1 is smaller than K there). The
        applied loads are Aitken-relaxed (Irons-Tuck): on a soft wing the plain iteration
        alternates with a contraction of about -0.4 per step and stops 0.5 % short after ten
        iterations; relaxed, it reaches tol in a few. The last shape change is kept in
        ``static_change`` [m] (and the run summary) as the residual of the start."""
        mbs = self.structure.mbs
        prev = None
        applied, r_prev, omega = None, None, 1.0
        for it in range(max_iterations):
            c = np.asarray(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))
            if self.element is not None:
                ns = self.node_states(c, np.zeros_like(c))
                for _ in range(self.element.uvlm.settings.wake_rows + 5):
                    F, M, _ = self.element.loads_at(ns)
                new = np.concatenate([F, M])
                if applied is not None:
                    r = new - applied
                    if r_prev is not None:
                        dr = (r - r_prev).ravel()
                        if float(dr @ dr) > 0.0:
                            omega = float(np.clip(-omega * (r_prev.ravel() @ dr) / (dr @ dr), 0.05, 1.5))
                    new, r_prev = applied + omega * r, r
                applied = new
                n = self.structure.n_stations
                self._loads.set(applied[:n], applied[n:])
            try:
                self._solve_static(mbs)
            except Exception as exc:  # noqa: BLE001
                raise SolverError(f"initial state: static aeroelastic solve failed at iteration {it + 1} "
                                  f"({str(exc).strip()}); speed beyond divergence, or a load the structure "
                                  "cannot carry (gravity on a soft card)?") from exc
            pos = self.node_state(np.asarray(mbs.systemData.GetODE2Coordinates()), np.zeros_like(c))[0]
            self.static_change = math.inf if prev is None else float(np.abs(pos - prev).max())
            if self.static_change < tol:
                break
            prev = pos
            if self.element is None:
                break
        # the equilibrium loads stay applied: Exudyn computes the initial accelerations with
        # the loads present before the first pre-step (zero loads would start a transient)
        self.static_iterations = it + 1

    def _relax_to(self, q: np.ndarray) -> None:
        """Static state of the nonlinear structure under the linear load f = K Phi q.

        Mapping a linear mode straight to poses (``StructuralModel.poses``) stretches the
        beams to second order (a rigid rotation by a tangent displacement); with the card's
        near-rigid axial and shear stiffness that is a large spurious force and the implicit
        integrator fails. The static solution under the load that produces Phi q in the
        linearized structure has the same first-order shape without that strain. Its
        Lie-group generalized force (global force, node-local moment) is applied as node
        loads fixed in space; the loads are removed afterwards.
        """
        mbs = self.structure.mbs
        lie = self.model.structure
        f = self.model.full.K @ self.model.full_vector(q)
        settings = self._static_settings()
        # the residual's round-off floor is ~2e-7 (near-rigid axial stiffness): an absolute goal
        # of 1e-9 is unreachable when the load, and with it the relative goal, is small (it
        # failed for q <= 1e-4 on the baseline card)
        settings.staticSolver.newton.absoluteTolerance = RELAX_ABSOLUTE_TOLERANCE
        j = lie.ode2_index[:, None] + np.arange(6)[None, :]
        forces = f[j[:, :3]]
        moments = np.einsum("nij,nj->ni", lie.node_frames, f[j[:, 3:]])
        self._loads.set(forces, moments)
        try:
            mbs.SolveStatic(settings)
        except Exception as exc:  # noqa: BLE001
            raise SolverError(f"initial state: static solve for the initial shape failed ({str(exc).strip()}); "
                              "try a smaller amplitude") from exc
        self._loads.set(np.zeros_like(forces), np.zeros_like(moments))
        self._zero_initial_accelerations = True

    # ------------------------------------------------------------------ state
    def node_states(self, c, c_t) -> NodeStates:
        """Node states (``zfold_mbs.plugin.NodeStates``: positions, node rotation matrices,
        velocities, global omegas, each (n, ...)) from ODE2 coordinates and rates."""
        x, p = self._positions_and_parameters(c)
        v = c_t[self._idx]
        w = 2.0 * np.einsum("nij,nj->ni", _G(p), v[:, 3:])
        return NodeStates(x, _quat_to_matrix(p), v[:, :3], w)

    def _positions_and_parameters(self, c):
        """Node positions (n, 3) and unit Euler parameters (n, 4) from ODE2 coordinates."""
        x = c[self._idx] + self._ref
        p = x[:, 3:]
        return x[:, :3], p / np.linalg.norm(p, axis=1)[:, None]

    def node_state(self, c, c_t):
        """Station positions (n, 3), section frames (n, 3, 3), velocities (n, 3), global omegas (n, 3)
        (the plugin's station map of :meth:`node_states`)."""
        return station_states(self.attachment, self.node_states(c, c_t))

    def station_poses(self, c):
        """Station positions (n, 3) and section frames (n, 3, 3) alone (what the recorder reads
        every structural step): :meth:`node_state` without the rates, the same values."""
        att = self.attachment
        if not (att.one_per_node and att.on_nodes):
            return self.node_state(c, np.zeros_like(c))[:2]
        x, p = self._positions_and_parameters(c)
        return x, _quat_to_matrix(p) @ att.axes

    # ------------------------------------------------------------------ run
    def run(self, progress: bool = False) -> SimulationResult:
        """Integrate ``settings.duration`` seconds; returns histories and summary.

        Steps: march the wake at the initial state (``InitialState.warmup_steps``), install
        the coupling pre-step (:class:`_Coupling`: predicted state -> UVLM step -> node
        loads, and the :class:`_Recorder` histories), run Exudyn's generalized-alpha
        solver, record the end state and summarize.

        A fold manoeuvre that took structural steps longer than ``FOLD_DT`` (a slow fold) and
        whose time integration failed is run again from the start with steps of at most
        ``FOLD_DT`` (this object is rebuilt; the summary then has ``fold_retry``, the first
        attempt's failure line).
        """
        try:
            return self._run(progress)
        except SolverError as exc:
            card, settings, model = self._args
            if self.schedule.is_fixed or self.dt <= FOLD_DT * (1 + 1e-9):
                raise
            first = str(exc)
            self.__init__(card, settings, model=self.model if model is None else model, fold_max_dt=FOLD_DT)
            result = self._run(progress)
            result.summary["fold_retry"] = first
            return result

    def _run(self, progress: bool) -> SimulationResult:
        s, mbs = self.settings, self.structure.mbs
        recorder = _Recorder(self)
        bar = _progress_bar(s.duration) if progress else None
        wall0 = time.perf_counter()
        coupling = _Coupling(self, recorder, bar, wall0)
        self._march_initial_wake()
        mbs.SetPreStepUserFunction(coupling.prestep)
        ok = True
        self._dynamic = True
        try:
            mbs.SolveDynamic(self._dynamic_settings(), exu.DynamicSolverType.GeneralizedAlpha)
        except Exception as exc:  # noqa: BLE001
            ok = False
            coupling.error = coupling.error or exc
        wall = time.perf_counter() - wall0
        if bar is not None:
            bar.n = round(s.duration, 6)
            bar.set_postfix_str(f"RTF {s.duration / wall:.2f}")
            bar.close()
        failure = None
        if coupling.error is not None:  # histories up to the failure are kept (completed: false)
            failure = (f"time integration stopped at step {coupling.step} of {self.n_steps} "
                       f"(t = {coupling.step * self.dt:.4g} s): {str(coupling.error).strip() or 'solver error'}")
        # final state
        c = np.asarray(mbs.systemData.GetODE2Coordinates())
        c_t = np.asarray(mbs.systemData.GetODE2Coordinates_t())
        pos, R, vel, om = self.node_state(c, c_t)
        t_end = self.n_steps * self.dt
        if failure is None:
            recorder.record(t_end, pos, R, coupling.loads)
            if s.snapshot_every is not None:
                recorder.snapshots.append(self._snapshot(t_end, pos, R))
        hist = recorder.histories()
        if failure is not None:
            t_end, ok = (float(hist["t"][-1]) if len(hist["t"]) else 0.0), False
        summary = self._summary(hist, t_end, wall, coupling, ok)
        if s.initial.kind == "static":  # how well the start is an equilibrium (fixed-point residual)
            summary["static_iterations"] = self.static_iterations
            summary["static_last_change_m"] = self.static_change if self.element is not None else 0.0
        result = SimulationResult(histories=hist, summary=summary, snapshots=recorder.snapshots,
                                  final_positions=pos, final_frames=R, final_velocities=vel, final_omegas=om)
        if failure is not None:
            summary["failure"] = failure
            raise SolverError(failure, partial=result) from coupling.error
        return result

    def _march_initial_wake(self) -> None:
        """March the wake with the structure held at its initial state (no rates)."""
        warm = self.settings.initial.warmup_steps
        if warm and self.element is not None:
            mbs = self.structure.mbs
            c0 = np.asarray(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
            state0 = self.node_states(c0, np.zeros_like(c0))
            for _ in range(warm):
                self.element.loads_at(state0)

    def _dynamic_settings(self) -> exu.SimulationSettings:
        """Generalized-alpha settings of the run (module docstring, "Integrator")."""
        s = self.settings
        ss = exu.SimulationSettings()
        ss.timeIntegration.numberOfSteps = self.n_steps
        ss.timeIntegration.endTime = self.n_steps * self.dt
        ss.timeIntegration.generalizedAlpha.spectralRadius = float(s.rho_inf)
        # a fold drives the hinges through the whole step: at 1e-5 the Newton error of its
        # histories (0.5 % of the tip twist) is a third of the time-step error; 1e-7 puts it
        # at 1e-4 (docs/simulation.md, "Accuracy of a fold run")
        ss.timeIntegration.newton.relativeTolerance = 1e-5 if self.schedule.is_fixed else FOLD_RELATIVE_TOLERANCE
        for key, value in self._newton_extra.items():
            setattr(ss.timeIntegration.newton, key, value)
        ss.timeIntegration.newton.absoluteTolerance = self._abs_tol
        ss.timeIntegration.verboseMode = self._verbose
        ss.timeIntegration.adaptiveStep = False  # a retried step would advance the UVLM twice
        if self._zero_initial_accelerations:
            # a displacement start released from its static load: the exact initial accelerations
            # -M^-1 K Phi q carry the card's stiff axial and shear content, which dt does not
            # resolve; generalized alpha's first predictor diverged on them (Newton residual
            # 2e6 -> 4e55, measured). Starting at rest in acceleration neglects them in the first
            # steps: small in the resolved modes (omega^2 q), damped by rho_inf in the others.
            ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
        ss.linearSolver.solverType = getattr(exu.LinearSolverType, self._linear_solver)
        # the sparsity pattern of the Jacobian is the same in every step: analyse it once
        # (bit-identical histories, measured; ~5 % of a fold run's wall time)
        ss.linearSolver.reuseAnalyzedPattern = True
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 1e9
        ss.show.computationTime = False
        ss.show.statistics = False
        return ss

    def _summary(self, hist: dict, t_end: float, wall: float, coupling: "_Coupling", ok: bool) -> dict:
        s = self.settings
        final_hinges = [float(hist[f"theta{h + 1}{h + 2}_deg"][-1]) if len(hist["t"]) else math.nan
                        for h in range(len(self.card.hinges))]
        return {
            "card": self.card.model.name,
            "speed_m_s": s.speed,
            "alpha_deg": math.degrees(s.alpha),
            "gravity": s.gravity,
            "duration_s": t_end,
            "wall_time_s": wall,
            "real_time_factor": t_end / wall,
            "steps": self.n_steps,
            "dt_aero_s": self.dt_aero,
            "dt_struct_s": self.dt,
            "substeps": self.substeps,
            "fold_max_dt_s": self.fold_max_dt,
            "aero_ms_per_step": 1e3 * coupling.aero_time / max(coupling.aero_steps, 1),
            "geometry": self.geometry if self.air else "none",
            "fold_from_deg": math.degrees(self.schedule.phi_from),
            "fold_to_deg": math.degrees(self.schedule.phi_to),
            "final_hinge_angles_deg": final_hinges,
            "max_hinge_schedule_error_deg": float(np.max(hist["hinge_schedule_error_deg"], initial=0.0)),
            "structural_damping": dict(self.damping_record),
            "completed": ok,
        }

    _verbose = 0
    _zero_initial_accelerations = False   # set by _relax_to (displacement starts)
    _abs_tol = 1e-5
    _newton_extra: dict = {"modifiedNewtonJacUpdatePerStep": True}  # fastest measured (benchmarks/simulate.py)
    _linear_solver = "EigenSparse"
    _rbm_sign = 1.0  # clamp joint torque about x is positive for upward lift (checked against the lift)

    def _snapshot(self, t, pos, R) -> dict:
        # the animation draws the panel corners: only that station set is placed (the same
        # map as attachment.place, half its cost)
        surfaces = [np.array(_place(m["corners"], pos, R)) for m in self.attachment.maps]
        wake = [np.array(g) for g in self.element.uvlm.wake_snapshot().grids] if self.element is not None else []
        return {"t": float(t), "surfaces": surfaces, "wake": wake, "beam": np.array(pos)}


def _progress_bar(duration: float):
    from tqdm import tqdm

    return tqdm(total=round(duration, 6), unit="s", desc="simulate", bar_format=(
        "{l_bar}{bar}| {n:.2f}/{total:.2f} s sim [{elapsed}<{remaining}, {postfix}]"))


class _Recorder:
    """Histories of one run (module docstring, "Outputs") and the animation snapshots."""

    def __init__(self, sim: Simulation):
        self.sim = sim
        st, geo = sim.structure, sim.structure.geometry
        self.tips = np.array([geo.stations(k)[-1] for k in range(sim.card.n_components)])
        n_c, n_h = len(self.tips), len(sim.card.hinges)
        keys = ["t", *(f"tip{k + 1}_twist_deg" for k in range(n_c)), *(f"theta{h + 1}{h + 2}_deg" for h in range(n_h)),
                *(f"tip{k + 1}_dz_m" for k in range(n_c)), "lift_N", "root_bending_moment_Nm",
                "hinge_schedule_error_deg"]
        self.rec: dict[str, list] = {k: [] for k in keys}
        self.snapshots: list = []
        self.next_snapshot = 0.0
        self.ref_fold = sim._signs * sim.schedule.phi_from
        self.lift_factor = 2.0 if sim.attachment.mirror else 1.0
        self.springs = st.hinge_springs

    def _hinge_rotations(self) -> list[float]:
        mbs = self.sim.structure.mbs
        return [float(np.ravel(mbs.GetObjectOutput(sp, exu.OutputVariableType.Rotation))[0]) for sp in self.springs]

    def record(self, t: float, pos: np.ndarray, R: np.ndarray, loads) -> None:
        sim, rec = self.sim, self.rec
        geo, mbs = sim.structure.geometry, sim.structure.mbs
        rec["t"].append(t)
        for k, i in enumerate(self.tips):
            rec[f"tip{k + 1}_twist_deg"].append(math.degrees(_log_y(geo.R0[i].T @ R[i])))
            rec[f"tip{k + 1}_dz_m"].append(pos[i, 2] - geo.r0[i, 2])
        ths = self._hinge_rotations()
        for h, th in enumerate(ths):
            rec[f"theta{h + 1}{h + 2}_deg"].append(math.degrees(self.ref_fold[h] + th))
        if not sim.schedule.is_fixed:
            target = sim._signs * sim.schedule.increment(t)
            rec["hinge_schedule_error_deg"].append(math.degrees(float(np.max(np.abs(np.array(ths) - target)))))
        else:
            rec["hinge_schedule_error_deg"].append(0.0)
        rec["lift_N"].append(self.lift_factor * (loads.panel_forces[:, 2].sum() if loads is not None else 0.0))
        torque = np.asarray(mbs.GetObjectOutput(sim._clamp, exu.OutputVariableType.TorqueLocal))
        rec["root_bending_moment_Nm"].append(float(torque[0]) * sim._rbm_sign)

    def maybe_snapshot(self, t: float, pos: np.ndarray, R: np.ndarray) -> None:
        every = self.sim.settings.snapshot_every
        if every is not None and t >= self.next_snapshot - 1e-12:
            self.next_snapshot += every
            self.snapshots.append(self.sim._snapshot(t, pos, R))

    def histories(self) -> dict:
        return {k: np.asarray(v, dtype=float) for k, v in self.rec.items()}


class _Coupling:
    """The pre-step of the staggered coupling (module docstring, "Coupling scheme").

    Exudyn calls :meth:`prestep` once per structural step with the time at the END of the
    step while its state is still the one at the start. Exceptions are kept in ``error``
    (a pre-step function must return False to stop the solver) and re-raised by ``run``.
    """

    def __init__(self, sim: Simulation, recorder: _Recorder, bar, wall0: float):
        self.sim, self.recorder, self.bar, self.wall0 = sim, recorder, bar, wall0
        s = sim.settings
        self.step = 0
        self.loads = None
        n_st = sim.structure.n_stations
        self.node_forces, self.node_moments = np.zeros((n_st, 3)), np.zeros((n_st, 3))
        self.error: Exception | None = None
        self.aero_time = 0.0
        self.aero_steps = 0
        self.tau = sim.dt_aero * (sim.substeps + 1) / (2 * sim.substeps) if s.predictor else 0.0
        self.damp = s.structural_damping > 0.0
        self.modal = sim.modal_damping
        # the damping loads act at the end of the structural step: predicted by dt_struct (the
        # aerodynamic load time tau differs from it with substeps)
        self.tau_struct = sim.dt if s.predictor else 0.0
        self.spring_drive = s.fold_drive == "spring" and not sim.schedule.is_fixed

    def _predicted_state(self, mbs_, c, c_t, tau: float | None = None) -> NodeStates:
        """Node states at the load time t_n + tau (second-order Taylor step; default tau: the
        aerodynamic load time)."""
        tau = self.tau if tau is None else tau
        if tau > 0.0:
            c_tt = np.asarray(mbs_.systemData.GetODE2Coordinates_tt())
            return self.sim.node_states(c + tau * c_t + 0.5 * tau**2 * c_tt, c_t + tau * c_tt)
        return self.sim.node_states(c, c_t)

    def _apply_loads(self, mbs_, aero_step: bool, c, c_t) -> None:
        sim, s = self.sim, self.sim.settings
        ns = self._predicted_state(mbs_, c, c_t)
        if aero_step:
            ta = time.perf_counter()
            self.node_forces, self.node_moments, self.loads = sim.element.loads_at(ns)
            self.aero_time += time.perf_counter() - ta
            self.aero_steps += 1
        fn, mn = self.node_forces.copy(), self.node_moments.copy()
        if self.damp:
            fn -= s.structural_damping * sim._node_mass[:, None] * ns.velocities
            mn -= s.structural_damping * sim._node_inertia[:, None] * ns.omegas
        if self.modal is not None:
            ns_d = ns if self.tau_struct == self.tau else self._predicted_state(mbs_, c, c_t, self.tau_struct)
            f_d, m_d = self.modal.loads(ns_d)
            fn += f_d
            mn += m_d
        sim._loads.set(fn, mn)

    def prestep(self, mbs_, t_end: float) -> bool:
        sim, s = self.sim, self.sim.settings
        t = t_end - sim.dt
        try:
            n = self.step
            c = np.asarray(mbs_.systemData.GetODE2Coordinates())
            c_t = np.asarray(mbs_.systemData.GetODE2Coordinates_t())
            aero_step = sim.air and n % sim.substeps == 0
            if aero_step or self.damp or self.modal is not None:
                self._apply_loads(mbs_, aero_step, c, c_t)
            if self.spring_drive:
                for h, spring in enumerate(sim.structure.hinge_springs):
                    mbs_.SetObjectParameter(spring, "offset", float(sim._signs[h] * sim.schedule.increment(t_end)))
            if n % s.record_every == 0:
                pos, R = sim.station_poses(c)
                self.recorder.record(t, pos, R, self.loads)
                self.recorder.maybe_snapshot(t, pos, R)
            self.step = n + 1
            if self.bar is not None and n % 10 == 0:
                wall = time.perf_counter() - self.wall0
                self.bar.n = round(min(t, s.duration), 6)
                self.bar.set_postfix_str(f"RTF {t / wall:.2f}" if wall > 0 else "", refresh=True)
            return True
        except Exception as exc:  # noqa: BLE001 - reported after the solver returns
            self.error = exc
            return False


def simulate(card: Card, settings: RunSettings, progress: bool = False,
             model: StructuralModel | None = None) -> SimulationResult:
    """Build and run (:class:`Simulation`)."""
    return Simulation(card, settings, model=model).run(progress=progress)
