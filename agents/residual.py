"""Residual policy on the eigenaxis slew: the agent's action is the eigenaxis law's plus a learnt residual
(imported by saved models: keep importable).

A residual agent (Johannink et al. 2019, "Residual reinforcement learning for robot control";
Silver et al. 2018, "Residual policy learning") flies

    a = clip(u_eig + residual_scale * clip(r, -1, 1), -1, 1),

``u_eig`` the normalised, saturated torque of the eigenaxis slew controller
(:class:`baselines.slew.EigenaxisSlewController` with its defaults, the ``eigenaxis`` baseline of
the harness: Petrov, Bodner & Alekseev 1970 minimum-time schedule planned at the episode's first
step, plus its trim) and ``r`` the network's action. The network sees the env's observation
followed by ``u_eig`` (3 entries). Its action head starts at zero (:class:`ResidualActorCriticPolicy`),
so the untrained agent flies the eigenaxis law exactly and PPO only has to improve on it.

The law keeps a plan per episode (axis, angle, schedule, clock), so the residual agent has state:

* training: :class:`ResidualVecEnv` wraps the training VecEnv (SB3's, the native adapter
  ``sc_attitude_env.sb3`` included): it plans each sub-env at its first observation (reset, or the
  auto-reset after ``done``), adds ``u_eig`` to the observation and turns the network's action into
  the env's;
* scoring: :class:`ResidualPolicy` speaks the ``predict`` protocol with the plans in ``state``;
  ``agents.policies.load_sb3`` builds one for every model whose policy is a
  :class:`ResidualActorCriticPolicy` (the residual is saved in the model zip), so
  ``python -m agents.evaluate --policy <zip>`` scores it with no extra flag. Like the ``eigenaxis``
  baseline it applies to rest-to-rest slews in the inertial frame only.

:class:`EigenaxisBase` is the controller's law evaluated for a batch of envs at once: the schedule's
reference (attitude, rate, step-averaged feedforward torque) is tabulated on the control grid when
the plan is made, and the trim is computed in NumPy over the batch; the tests check it against
``EigenaxisSlewController.predict`` step by step. Train with the hyperparameter
``residual: {base: eigenaxis, scale: s}`` (:mod:`agents.train`, PPO only).

The base may carry three loops (:class:`BaseLoops`, ``base_kwargs`` :data:`LOOP_KWARGS`, all off by
default): integral action on the trim error, a wheel loop that measures the body torque the
wheels delivered (from the observed wheel momenta) and makes up the shortfall of a failed or stuck
wheel, and a recovery from a momentum freeze (a stuck wheel that has driven every wheel to capacity:
the body is brought to the target by rotations whose wheel momenta stay inside the box,
:func:`cone_rotations`); and a rate observer for the trim. Their states ride in the base's state
next to the plan; with all off the base is the law exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from agents.action_gain import GainActorCriticPolicy
from baselines.slew import _GAUSS_W, _GAUSS_X, EigenaxisSlewController, SlewPlan
from sc_attitude_env.core.quaternion import dcm, quat_canonical, quat_conj, quat_mul

__all__ = [
    "BASES",
    "EigenaxisBase",
    "ResidualActorCriticPolicy",
    "ResidualAgent",
    "ResidualPolicy",
    "ResidualVecEnv",
    "base_model_mismatch",
    "check_residual",
    "residual_of",
]

BASES = ("eigenaxis",)
"""Base laws a residual agent can be built on."""

BASE_DIM = 3
"""Entries the residual wrapper appends to the observation (the base law's action)."""


BASE_KWARGS = ("torque_margin", "rate_margin", "trim_bandwidth", "trim_damping", "capacity_margin")
"""Options of the eigenaxis law a residual agent may set (``base_kwargs``; default: the ``eigenaxis`` baseline's)."""

LOOP_KWARGS = (
    "integral_gain",
    "integral_zone",
    "integral_limit",
    "wheel_loop_gain",
    "wheel_loop_limit",
    "recovery_torque",
    "recovery_rate",
    "rate_observer_gain",
)
"""Options of the base's optional loops and observer (``base_kwargs`` too; :class:`BaseLoops`, default all off)."""

FREEZE_SPEED = 0.97
"""Momentum freeze: every wheel's speed at least this fraction of ``Omega_max`` ..."""
FREEZE_RATE = 0.01
"""... and the measured body rate under this [rad/s], with the plan ended and the error angle over
the env's ``success_angle`` (:class:`BaseLoops` recovery)."""
MAX_RECOVERIES = 3
"""Recovery plans per episode at most (a plan whose end still misses the target is replanned)."""
FAULT_EVIDENCE = 1.0
"""Least accumulated torque mismatch [N m] that names a wheel as the failed one (below it: no plan)."""


@dataclass(frozen=True)
class BaseLoops:
    """Three optional loops and a rate observer around the eigenaxis law (all off by default: the law exactly).

    * **integral action** on the trim's attitude error ``theta_err`` (Wie 2008, section 7.3):
      ``M += -integral_gain J z``, ``z = integral of theta_err dt`` [rad s], integrated only once the
      schedule has ended and while ``|theta_err| < integral_zone`` (conditional integration), not
      into an axis whose command is saturated in the direction ``z`` would push it, and clamped to
      ``|integral_gain (J z)_i| <= integral_limit M_max,i``. ``integral_gain`` [1/s^3]: with the
      trim's ``J (wn^2 theta + 2 zeta wn w)`` the loop per axis is ``s^3 + 2 zeta wn g s^2 + wn^2 g s
      + k_i g`` for an actuator delivering ``g`` times the command, stable for ``k_i < 2 zeta wn^3 g``
      (Routh): 0.225 at the defaults (``wn = 0.5``, ``zeta = 0.9``) and ``g = 1``, 0.056 along the
      weak direction of the 4-wheel pyramid with one wheel failed (``g = 1 - (A+ A)_kk = 0.25``).
      It removes the trim's steady offset ``d / (J wn^2)`` under a constant disturbance ``d``.
    * **wheel loop** (torque tracking from the measured wheel momenta; envs with wheels only): the
      body torque the wheels delivered over the last step is ``D = -A (h_t - h_{t-1}) / dt``
      (``h_k = I_w (a_k^T w + Omega_k)``, ``Omega_k`` from the observation); the loop adds ``c`` to
      the command with ``c_{t+1} = c_t + wheel_loop_gain (M_{t} - D)``, ``M_t`` the body torque the
      last action asked for (the env's action times ``M_max``, less ``c_t``), ``|c_i| <=
      wheel_loop_limit M_max,i``. A wheel that is off or stuck leaves the pseudo-inverse
      allocation of the env short (the pyramid with wheel ``k`` failed delivers ``M - a_k (A+ M)_k``,
      only 0.25 of the command along ``a_k``, plus the stuck wheel's torque): the loop measures and
      makes up the difference within one to a few steps. Without wheels it does nothing.
    * **recovery from a momentum freeze** (envs with wheels only; ``recovery_torque`` > 0): a wheel
      stuck at a fixed torque spins up to its speed limit. With no external torque the total
      momentum stays zero, ``J w = -A h`` (SPEC 8.1), so at rest ``A h = 0``: the wheel momenta are
      in the null space of ``A`` with the stuck wheel at capacity, which on the pyramid puts *every*
      wheel at capacity, and the body freezes wherever it is (measured: the law alone stops 48 deg
      off on ``fault-stuck-002``). The body can still turn: a healthy wheel ``k`` at capacity can
      only move inwards, which gives the body a rate along ``J^-1 sign(h_k) a_k``; rates in the cone
      of those three directions are reachable and return the wheels to capacity when the body stops
      again. Any rotation is a product of at most a few rotations about axes in an open cone, so the
      recovery plans the shortest such sequence to the target (:func:`cone_rotations`, each a
      minimum-time eigenaxis schedule at ``recovery_torque`` times the torque bound and at most
      ``recovery_rate`` [rad/s], capped so no wheel swings by more than its capacity) and the trim
      tracks it as it tracks a slew plan. It starts when every wheel runs at :data:`FREEZE_SPEED` of
      its limit, the body rate is under :data:`FREEZE_RATE`, the plan has ended and the error angle
      is over the env's ``success_angle``; the failed wheel is the one whose measured torque
      ``(h_t - h_{t-1}) / dt`` has strayed most from the torque the allocation asked of it while it
      was below its speed limit (accumulated with a 0.99 decay per step, at least
      :data:`FAULT_EVIDENCE`). At most :data:`MAX_RECOVERIES` plans per episode. It uses nothing the
      observation lacks (wheel speeds, attitude error, rate): the fault is not read from ``info``.
    * **rate observer** (``rate_observer_gain`` ``K`` in (0, 1], 0 = off): the trim uses an estimate
      of the body rate instead of the gyro's reading, ``w_pred = w + dt J^-1 (M - w x (J w + A h))``
      (Euler's equation on the nominal model with the body torque ``M`` the last action sent; when
      the env has wheels and a wheel loop or recovery is on, ``M`` is the torque the wheels
      delivered, ``-A (h_t - h_{t-1}) / dt`` from the observed wheel momenta, and ``A h`` enters the
      gyroscopic term, so a saturated or failed wheel does not fool the model), then
      ``w = w_pred + K (w_meas - w_pred)`` (a fixed-gain observer; ``K = 1`` is the gyro as is).
      Below 1 it averages the gyro's white noise against the model's prediction, so the derivative
      term injects less noise into the torque; too low a gain trusts the model through an
      actuator lag it does not know (measured on the base: MEMS x50 0 -> 5 of 10 at ``K = 0.3`` with
      the 2 s lag still 10 of 10; at 0.15, x50 9 of 10 but the 2 s lag 1 of 10).
    """

    integral_gain: float = 0.0
    integral_zone: float = math.radians(10.0)
    integral_limit: float = 0.3
    wheel_loop_gain: float = 0.0
    wheel_loop_limit: float = 0.5
    recovery_torque: float = 0.0
    recovery_rate: float = 0.15
    rate_observer_gain: float = 0.0

    def __post_init__(self) -> None:
        for name, lo, hi, lo_open in (
            ("integral_gain", 0.0, 1.0, False),
            ("integral_zone", 0.0, math.pi, True),
            ("integral_limit", 0.0, 1.0, False),
            ("wheel_loop_gain", 0.0, 1.0, False),
            ("wheel_loop_limit", 0.0, 2.0, False),
            ("recovery_torque", 0.0, 1.0, False),
            ("recovery_rate", 0.0, 1.0, True),
            ("rate_observer_gain", 0.0, 1.0, False),
        ):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            ok = ok and (v > lo if lo_open else v >= lo) and v <= hi
            if not ok:
                raise ValueError(f"{name} must be a number in {'(' if lo_open else '['}{lo:g}, {hi:g}], got {v!r}")

    @property
    def integral(self) -> bool:
        return self.integral_gain > 0.0

    @property
    def wheel_loop(self) -> bool:
        return self.wheel_loop_gain > 0.0

    @property
    def recovery(self) -> bool:
        return self.recovery_torque > 0.0

    @property
    def observer(self) -> bool:
        return self.rate_observer_gain > 0.0

    @property
    def active(self) -> bool:
        return self.integral or self.wheel_loop or self.recovery or self.observer


def split_base_kwargs(kw: dict[str, Any] | None) -> tuple[dict[str, float], BaseLoops]:
    """``base_kwargs`` as (the eigenaxis law's options, :class:`BaseLoops`)."""
    kw = dict(kw or {})
    law = {k: float(v) for k, v in kw.items() if k in BASE_KWARGS}
    loops = BaseLoops(**{k: float(v) for k, v in kw.items() if k in LOOP_KWARGS})
    return law, loops


def check_residual(value: Any, name: str = "residual") -> dict[str, Any] | None:
    """``None``, or ``{base: eigenaxis, scale: s, base_kwargs: {...}}`` with ``s`` in (0, 2] (default 1)
    and ``base_kwargs`` options of :class:`~baselines.slew.EigenaxisSlewController` among
    :data:`BASE_KWARGS` (default none: the ``eigenaxis`` baseline); ``ValueError`` naming ``name``."""
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) - {"base", "scale", "base_kwargs"}:
        raise ValueError(
            f"{name} must be a mapping {{base: eigenaxis, scale: <number in (0, 2]>, base_kwargs: {{...}}}}, "
            f"got {value!r}"
        )
    base = value.get("base", "eigenaxis")
    if base not in BASES:
        raise ValueError(f"{name}.base must be one of {', '.join(BASES)}, got {base!r}")
    scale = value.get("scale", 1.0)
    try:
        s = float(scale)
    except (TypeError, ValueError):
        s = math.nan
    if isinstance(scale, bool) or not (0.0 < s <= 2.0):
        raise ValueError(f"{name}.scale must be a number in (0, 2], got {scale!r}")
    kw = value.get("base_kwargs") or {}
    if not isinstance(kw, dict) or set(kw) - set(BASE_KWARGS) - set(LOOP_KWARGS):
        raise ValueError(f"{name}.base_kwargs must be a mapping of {', '.join(BASE_KWARGS + LOOP_KWARGS)}, got {kw!r}")
    try:
        kw = {k: float(v) for k, v in kw.items()}
        law, _ = split_base_kwargs(kw)  # the loops validate their options
        EigenaxisSlewController(np.ones(3), 1.0, 1.0, 0.1, **law)  # the law validates its own (ranges)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}.base_kwargs: {exc}") from None
    out = {"base": base, "scale": s}
    if kw:
        out["base_kwargs"] = kw
    return out


# -- recovery from a momentum freeze: rotations about axes in a cone --------------------------------
def _rotation(axis: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * axis])


def cone_rotations(
    d: NDArray[np.float64], generators: NDArray[np.float64], n: int, starts: int = 12, seed: int = 0
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Sequences of ``n`` rotations about body axes inside the cone of ``generators`` (3, 3) (rows,
    any length) that take the error quaternion ``d`` (4,) to the target: ``d (x) R(u_1, phi_1) (x)
    ... (x) R(u_n, phi_n) = +-1`` with ``u_i = sum_k c_ik g_k / |.|``, ``c_ik > 0``, ``phi_i`` in
    ``(0, 2 pi)`` (a rotation about ``u`` by more than ``pi`` is the long way round, which a cone
    needs when ``-u`` is outside it). ``n = 1``: the error's own axis or its opposite, if inside;
    ``n >= 2``: least squares (SciPy) from ``starts`` random starts (``seed``: the same sequences on
    every call). Returns every exact solution found as ``(axes (n, 3), angles (n,))``, possibly none."""
    from scipy.optimize import least_squares

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer (rotations in the sequence), got {n!r}")
    G = np.asarray(generators, dtype=np.float64)
    if G.shape != (3, 3) or not np.all(np.isfinite(G)) or abs(np.linalg.det(G)) < 1e-12:
        raise ValueError(f"generators must be 3 finite, linearly independent body vectors (3, 3), got {G.tolist()}")
    d = np.asarray(d, dtype=np.float64)
    if d.shape != (4,) or not np.all(np.isfinite(d)) or not np.linalg.norm(d) > 0.0:
        raise ValueError(f"d must be a finite non-zero quaternion (4,), got {d.tolist()}")
    G = G / np.linalg.norm(G, axis=1, keepdims=True)
    d = quat_canonical(d / np.linalg.norm(d))

    def unpack(x: NDArray) -> tuple[NDArray, NDArray]:
        x = x.reshape(n, 4)
        u = (x[:, :3] ** 2 + 1e-3) @ G
        return u / np.linalg.norm(u, axis=1, keepdims=True), 2.0 * math.pi / (1.0 + np.exp(-x[:, 3]))

    def residual(x: NDArray) -> NDArray:
        q = d
        for u, phi in zip(*unpack(x)):
            q = quat_mul(q, _rotation(u, float(phi)))
        return quat_canonical(q)[1:]

    if n == 1:  # closed form: the error axis itself (or its opposite, the long way round) inside the cone
        r = quat_conj(d)
        s = float(np.linalg.norm(r[1:]))
        found = []
        if s > 0.0:
            angle = 2.0 * math.atan2(s, float(r[0]))
            for axis, phi in ((r[1:] / s, angle), (-r[1:] / s, 2.0 * math.pi - angle)):
                if np.all(np.linalg.solve(G.T, axis) > 0.0):
                    found.append((axis[None, :], np.array([phi])))
        return found
    rng = np.random.default_rng(seed)
    found = []
    for _ in range(starts):
        sol = least_squares(residual, rng.normal(size=4 * n), xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=400)
        if np.linalg.norm(sol.fun) < 1e-9:
            found.append(unpack(sol.x))
    return found


# -- the base law, batched ------------------------------------------------------------------------
@dataclass(frozen=True)
class _Track:
    """One env's plan tabulated on the control grid: row ``k`` is the reference over ``[t_k, t_k + dt]``.

    ``d_ref`` (K, 4) scheduled error quaternion, ``w_ref`` (K, 3) scheduled body rate [rad/s] (body
    axes of the plan), ``m_ff`` (K, 3) step-averaged feedforward torque [N m]; the last row (the
    target at rest) holds for every later step."""

    d_ref: NDArray[np.float64]
    w_ref: NDArray[np.float64]
    m_ff: NDArray[np.float64]


def _base_model(cfg: Any) -> dict[str, Any]:
    """What :meth:`EigenaxisBase.from_env` reads of an env's public config: the law's
    :class:`baselines.policy.PlantModel` and the wheel loop's and success test's fields."""
    import dataclasses

    from baselines.policy import PlantModel

    plant = PlantModel.from_config(cfg)
    out = {f.name: getattr(plant, f.name) for f in dataclasses.fields(plant)}
    for name in ("wheel_inertia", "wheel_max_speed", "wheel_max_torque", "success_angle"):
        out[name] = getattr(cfg, name)
    return out


def base_model_mismatch(a: Any, b: Any) -> str | None:
    """The first field of the base law's model (:func:`_base_model`: the nominal plant, wheels and
    success angle) in which the public configs ``a`` and ``b`` differ, or None: the same
    :class:`EigenaxisBase` flies both. Fields the law cannot see (sensors, lag, delay, authority,
    faults, disturbances, the true plant's draws) may differ."""
    ma, mb = _base_model(a), _base_model(b)
    for name, va in ma.items():
        vb = mb[name]
        if va is None or vb is None:
            same = va is None and vb is None
        elif isinstance(va, np.ndarray) or isinstance(vb, np.ndarray):
            same = np.shape(va) == np.shape(vb) and bool(np.array_equal(va, vb))
        else:
            same = va == vb
        if not same:
            return name
    return None


class EigenaxisBase:
    """:class:`~baselines.slew.EigenaxisSlewController`'s law for a batch of envs (see the module
    docstring), with the optional :class:`BaseLoops`.

    ``controller``: the law (planning, gains, bounds); ``loops``: the loops (None: off, the law
    exactly); ``wheels``: ``(A (3, N), I_w [kg m^2], Omega_max [rad/s])`` of the env's wheels, needed
    by the wheel loop (None: no wheels, the wheel loop does nothing). The per-env state is a tuple
    ``(tracks, steps)``: an object array ``(n,)`` of plans tabulated on the grid and the step index
    ``(n,)`` of each env's clock, followed, when a loop is on, by ``z`` (n, 3) [rad s], ``c`` (n, 3)
    [N m], ``h`` (n, N) [N m s] (the wheels' momenta at the last observation), ``m`` (n, 3) [N m]
    (the torque the last action asked for, less ``c``), ``valid`` (n,) (``h`` and ``m`` are set),
    ``mismatch`` (n, N) [N m] (the recovery's fault evidence per wheel), ``speed`` (n, N) (the wheel
    speeds over ``Omega_max`` at the last observation), ``recoveries`` (n,) (plans made so far) and
    ``w_hat`` (n, 3) [rad/s] (the rate observer's estimate).
    ``wheels`` may carry a fourth entry, the motor torque bound ``u_max`` [N m] (default 1).
    ``success_angle`` [rad]: the recovery's error threshold (the env's).
    """

    def __init__(
        self,
        controller: EigenaxisSlewController,
        loops: BaseLoops | None = None,
        wheels: tuple[NDArray, float, float] | tuple[NDArray, float, float, float] | None = None,
        success_angle: float = math.radians(1.0),
    ):
        if not isinstance(controller, EigenaxisSlewController):
            raise ValueError(f"controller must be an EigenaxisSlewController, got {type(controller).__name__}")
        self.controller = controller
        self.obs_dim = int(controller.obs_dim)
        self.loops = loops if loops is not None and loops.active else None
        self.wheels = None
        self.wheel_max_torque = 1.0
        self.success_angle = float(success_angle)
        if wheels is not None and "wheel_momentum" in controller.obs_layout:
            A, iw, omax = wheels[:3]
            self.wheels = (np.asarray(A, dtype=np.float64), float(iw), float(omax))
            if len(wheels) > 3:
                self.wheel_max_torque = float(wheels[3])

    @classmethod
    def from_env(cls, env: Any, **kwargs: Any) -> EigenaxisBase:
        """The ``eigenaxis`` baseline of ``env`` (its public config; ``kwargs``: the controller's
        options and the loops' (:data:`LOOP_KWARGS`))."""
        from baselines.policy import env_config

        law, loops = split_base_kwargs(kwargs)
        ctl = EigenaxisSlewController.from_env(env, **law)
        cfg = env_config(env)
        wheels = None
        if (loops.wheel_loop or loops.recovery) and getattr(ctl, "wheel_allocation", None) is not None:
            A = np.linalg.pinv(ctl.wheel_allocation)
            wheels = (A, cfg.wheel_inertia, cfg.wheel_max_speed, cfg.wheel_max_torque)
        return cls(ctl, loops, wheels, success_angle=cfg.success_angle)

    @property
    def n_wheels(self) -> int:
        return 0 if self.wheels is None else self.wheels[0].shape[1]

    def _table(self, plan: SlewPlan, n_rows: int) -> _Track:
        ctl = self.controller
        if plan.schedule is None:
            z = np.zeros((1, 3))
            return _Track(plan.d_start[None, :].copy(), z, z.copy())
        sch, e, dt = plan.schedule, plan.axis, ctl.control_dt
        # the controller's clock: 0, then += control_dt per step (sequential sums, as it adds them)
        t = np.add.accumulate(np.concatenate([[0.0], np.full(n_rows - 1, dt)]))
        phi = np.asarray(sch.phi(t), dtype=np.float64)
        rate = np.asarray(sch.rate(t), dtype=np.float64)
        half = 0.5 * phi
        rot = np.concatenate([np.cos(half)[:, None], np.sin(half)[:, None] * e], axis=1)
        d_ref = quat_mul(plan.d_start[None, :], rot)
        tg = t[:, None] + 0.5 * dt * (_GAUSS_X + 1.0)
        mean_s2 = 0.5 * np.sum(_GAUSS_W * np.asarray(sch.rate(tg)) ** 2, axis=1)
        mean_acc = (np.asarray(sch.rate(t + dt)) - rate) / dt
        m_ff = sch.c * mean_acc[:, None] + sch.g * mean_s2[:, None]
        return _Track(d_ref, rate[:, None] * e, m_ff)

    def plan(self, obs: NDArray[np.float64]) -> _Track:
        """The tabulated plan for one observation ``(obs_dim,)`` taken at the start of a slew."""
        ctl = self.controller
        plan = ctl._plan(ctl.split(np.asarray(obs, dtype=np.float64)[None, :])["d"][0])
        # rows up to two steps past the schedule's end: from there on the reference is the target at rest
        n_rows = 1 if plan.schedule is None else int(math.ceil(plan.duration / ctl.control_dt)) + 3
        return self._table(plan, n_rows)

    def _momenta(self, parts: dict[str, NDArray]) -> NDArray[np.float64]:
        """The wheels' absolute momenta ``h = I_w (A^T w + Omega)`` (n, N) [N m s] from the observation."""
        A, iw, omax = self.wheels
        return iw * (parts["w_rel"] @ A + parts["wheel_momentum"] * omax)

    def start(self, obs: NDArray, starts: NDArray[np.bool_], state: Any = None) -> tuple:
        """``state`` with the envs where ``starts`` replanned from ``obs`` ``(n, obs_dim)`` (clock 0,
        loops reset); ``state=None``: every env starts. The wheel loop takes its measurement here
        (the torque delivered since the last observation)."""
        obs = np.asarray(obs, dtype=np.float64)
        n = obs.shape[0]
        if state is None:
            tracks, steps = np.empty(n, dtype=object), np.zeros(n, dtype=np.int64)
            starts = np.ones(n, dtype=bool)
            if self.loops is not None:
                nw = self.n_wheels
                loop = [np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, nw)), np.zeros((n, 3)), np.zeros(n, bool)]
                loop += [np.zeros((n, nw)), np.zeros((n, nw)), np.zeros(n, np.int64), np.zeros((n, 3))]
        else:
            tracks, steps = state[0].copy(), np.array(state[1], dtype=np.int64)
            if self.loops is not None:
                loop = [np.array(x) for x in state[2:11]]
        for i in np.flatnonzero(starts):
            tracks[i], steps[i] = self.plan(obs[i]), 0
        if self.loops is None:
            return tracks, steps
        z, c, h_prev, m_prev, valid, mismatch, speed, recoveries, w_hat = loop
        starts = np.asarray(starts, dtype=bool)
        ctl = self.controller
        parts = ctl.split(obs)
        h = delivered = None
        if self.wheels is not None:  # the wheels' momenta, and the body torque they delivered over the step
            h = self._momenta(parts)
            delivered = -(h - h_prev) @ self.wheels[0].T / ctl.control_dt
        if self.loops.observer:  # before the resets below: the torque the step sent is m_prev + c
            torque = m_prev + c if delivered is None else delivered
            w_hat = self._observe(parts, h, w_hat, torque, valid & ~starts)
        z[starts], c[starts], valid[starts] = 0.0, 0.0, False
        mismatch[starts], recoveries[starts] = 0.0, 0
        if self.wheels is not None:
            if self.loops.wheel_loop:
                lim = self.loops.wheel_loop_limit * ctl.max_torque
                c_new = np.clip(c + self.loops.wheel_loop_gain * (m_prev - delivered), -lim, lim)
            if self.loops.recovery:
                self._recover(parts, h, h_prev, m_prev + c, valid, speed, mismatch, recoveries, tracks, steps, z)
                speed = np.array(parts["wheel_momentum"], dtype=np.float64)
            if self.loops.wheel_loop:
                c = np.where(valid[:, None], c_new, c)
            h_prev = h
        return (tracks, steps, z, c, h_prev, m_prev, valid, mismatch, speed, recoveries, w_hat)

    def _observe(
        self, parts: dict[str, NDArray], h: NDArray | None, w_hat: NDArray, m_sent: NDArray, valid: NDArray
    ) -> NDArray[np.float64]:
        """The rate observer (:class:`BaseLoops`): ``w_hat`` (n, 3) one step on from the body torque
        ``m_sent`` (n, 3) (the one sent; with wheels, the one they delivered, measured from their
        momenta ``h`` (n, N)), corrected towards the gyro's reading in ``parts`` (the observation's);
        the reading itself where not ``valid`` (an episode's first observation)."""
        ctl = self.controller
        w_m = parts["w_rel"]
        J = ctl.inertia
        momentum = w_hat @ J.T
        if h is not None:
            momentum = momentum + h @ self.wheels[0].T
        w_pred = w_hat + ctl.control_dt * np.linalg.solve(J, (m_sent - np.cross(w_hat, momentum)).T).T
        out = w_pred + self.loops.rate_observer_gain * (w_m - w_pred)
        return np.where(valid[:, None], out, w_m)

    def _recover(self, parts, h, h_prev, m_sent, valid, speed, mismatch, recoveries, tracks, steps, z) -> None:
        """The recovery loop (:class:`BaseLoops`), in place: accumulate each wheel's torque mismatch
        (``m_sent`` (n, 3) the body torque the last action sent) and replan the envs whose body is
        frozen at the wheels' capacity away from the target."""
        ctl = self.controller
        now = np.abs(parts["wheel_momentum"])
        asked = np.clip(-(m_sent @ ctl.wheel_allocation.T), -self.wheel_max_torque, self.wheel_max_torque)
        free = (now < FREEZE_SPEED) & (np.abs(speed) < FREEZE_SPEED) & valid[:, None]
        mismatch *= 0.99
        mismatch += np.where(free, np.abs((h - h_prev) / ctl.control_dt - asked), 0.0)
        angle = 2.0 * np.arccos(np.clip(np.abs(parts["d"][:, 0]), 0.0, 1.0))
        frozen = np.all(now >= FREEZE_SPEED, axis=1) & (np.linalg.norm(parts["w_rel"], axis=1) < FREEZE_RATE)
        frozen &= (angle > self.success_angle) & valid & (recoveries < MAX_RECOVERIES)
        for i in np.flatnonzero(frozen):
            if steps[i] < tracks[i].d_ref.shape[0] - 1:  # the plan (slew or recovery) still runs
                continue
            recoveries[i] += 1
            if np.max(mismatch[i]) < FAULT_EVIDENCE:
                continue
            track = self._recovery_track(parts["d"][i], h[i], int(np.argmax(mismatch[i])))
            if track is not None:
                tracks[i], steps[i], z[i] = track, 0, 0.0

    def _recovery_track(self, d: NDArray, h: NDArray, failed: int) -> _Track | None:
        """The recovery plan from error quaternion ``d`` with the wheels frozen at momenta ``h`` (N,)
        and wheel ``failed`` out: the quickest sequence of one or two (else three) rotations about
        axes in the reachable cone (:func:`cone_rotations`), each a minimum-time eigenaxis schedule
        tabulated like a slew plan and followed by 3 rest rows; None if no sequence was found."""
        from baselines.eigenaxis import eigenaxis_min_time
        from baselines.slew import SlewMode

        ctl, loops = self.controller, self.loops
        A, _, _ = self.wheels
        J = ctl.inertia
        healthy = [k for k in range(A.shape[1]) if k != failed]
        if len(healthy) != 3:
            return None
        A_h = A[:, healthy]
        gens = np.linalg.solve(J, A_h * np.sign(h[healthy])).T
        capacity = self.wheels[1] * self.wheels[2]
        torque = loops.recovery_torque * ctl.max_torque
        best = None
        for n in (1, 2, 3):
            for axes, angles in cone_rotations(d, gens, n):
                scheds = []
                for u, phi in zip(axes, angles):
                    swing = float(np.max(np.abs(np.linalg.solve(A_h, J @ u))))  # wheel momentum per rad/s
                    rate = min(loops.recovery_rate, capacity / swing)
                    scheds.append(eigenaxis_min_time(J, u, float(phi), torque, max_rate=rate).schedule)
                total = sum(s.time for s in scheds)
                if best is None or total < best[0]:
                    best = (total, axes, angles, scheds)
            if best is not None and n >= 2:
                break
        if best is None:
            return None
        rows, q = [], quat_canonical(np.asarray(d, dtype=np.float64))
        for u, phi, sched in zip(*best[1:]):
            plan = SlewPlan(q, u, float(phi), sched, SlewMode.MIN_TIME)
            rows.append(self._table(plan, int(math.ceil(sched.time / ctl.control_dt)) + 3))
            q = quat_mul(q, _rotation(u, float(phi)))
        return _Track(*(np.concatenate([getattr(r, f) for r in rows]) for f in ("d_ref", "w_ref", "m_ff")))

    def _errors(self, obs: NDArray, state: tuple) -> tuple[dict[str, NDArray], NDArray, NDArray, NDArray]:
        """The observation's parts and ``(d_ref, w_ref, m_ff)``: each env's plan at its clock."""
        tracks, steps = state[0], state[1]
        parts = self.controller.split(np.asarray(obs, dtype=np.float64))
        rows = [min(int(k), tr.d_ref.shape[0] - 1) for tr, k in zip(tracks, steps)]
        d_ref = np.stack([tr.d_ref[r] for tr, r in zip(tracks, rows)])
        w_ref = np.stack([tr.w_ref[r] for tr, r in zip(tracks, rows)])
        m_ff = np.stack([tr.m_ff[r] for tr, r in zip(tracks, rows)])
        return parts, d_ref, w_ref, m_ff

    def recovering(self, state: tuple) -> NDArray[np.bool_]:
        """``(n,)`` True where the env flies a recovery plan (:class:`BaseLoops`) that has not ended:
        the residual agents add nothing to the base there (:func:`_compose`)."""
        n = len(state[0])
        if self.loops is None or not self.loops.recovery:
            return np.zeros(n, dtype=bool)
        ended = np.array([int(k) >= tr.d_ref.shape[0] - 1 for tr, k in zip(state[0], state[1])], dtype=bool)
        return (np.asarray(state[9]) > 0) & ~ended

    def law_torque(self, obs: NDArray, state: tuple) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The eigenaxis law's torque ``(n, 3)`` [N m] (without the loops) and the trim's attitude error
        ``theta_err`` ``(n, 3)`` [rad]."""
        ctl = self.controller
        parts, d_ref, w_ref, m_ff = self._errors(obs, state)
        d, w = parts["d"], parts["w_rel"]
        if self.loops is not None and self.loops.observer:
            w = np.asarray(state[10], dtype=np.float64)
        J, wn, zeta = ctl.inertia, ctl.trim_bandwidth, ctl.trim_damping
        dq = quat_canonical(quat_mul(quat_conj(d_ref), d))  # conj(L_ref) (x) L
        w_ref_b = np.einsum("nij,nj->ni", dcm(dq), w_ref)
        theta_err = 2.0 * dq[:, 1:]
        m_gyro = np.cross(w, w @ J.T) - np.cross(w_ref_b, w_ref_b @ J.T)
        m_trim = -(wn * wn * theta_err + 2.0 * zeta * wn * (w - w_ref_b)) @ J.T
        return m_ff + m_gyro + m_trim, theta_err

    def torque(self, obs: NDArray, state: tuple) -> NDArray[np.float64]:
        """The law's torque ``(n, 3)`` [N m] for ``obs`` ``(n, obs_dim)`` at each env's clock, with the
        loops' terms (no step)."""
        m, _ = self.law_torque(obs, state)
        if self.loops is None:
            return m
        z, c = state[2], state[3]
        if self.loops.integral:
            m = m - self.loops.integral_gain * (z @ self.controller.inertia.T)
        return m + c

    def action(self, obs: NDArray, state: tuple) -> NDArray[np.float32]:
        """The law's action ``(n, 3)`` (normalised, saturated, float32 like the controller's ``predict``)."""
        return self.controller.normalise(self.torque(obs, state))

    def advance(self, state: tuple, obs: NDArray | None = None, action: NDArray | None = None) -> tuple:
        """``state`` one control step later; with loops, ``obs`` (n, obs_dim) is the observation the
        step's action was computed from and ``action`` (n, 3) the env action actually sent (the
        base's plus any residual): the integral integrates, the wheel loop remembers what was asked."""
        steps = np.asarray(state[1], dtype=np.int64) + 1
        if self.loops is None:
            return state[0], steps
        if obs is None or action is None:
            raise ValueError("advance needs obs and the action sent when the base has loops")
        ctl, loops = self.controller, self.loops
        z, c, h_prev, m_prev, valid = (np.array(x) for x in state[2:7])
        if loops.integral:
            m_law, theta = self.law_torque(obs, state)
            ended = np.array([int(k) >= tr.d_ref.shape[0] - 1 for tr, k in zip(state[0], state[1])])
            m = m_law - loops.integral_gain * (z @ ctl.inertia.T) + c
            deeper = (np.abs(m) >= ctl.max_torque) & (np.sign(m) == -np.sign(theta))
            run = (ended & (np.linalg.norm(theta, axis=1) < loops.integral_zone))[:, None] & ~deeper
            z = np.where(run, z + ctl.control_dt * theta, z)
            lim = loops.integral_limit * ctl.max_torque
            zj = np.clip(loops.integral_gain * (z @ ctl.inertia.T), -lim, lim)
            z = np.linalg.solve(ctl.inertia, zj.T).T / loops.integral_gain
        if self.wheels is not None or loops.observer:
            m_prev = np.asarray(action, dtype=np.float64).reshape(-1, 3) * ctl.max_torque - c
            valid = np.ones_like(valid)
        return (state[0], steps, z, c, h_prev, m_prev, valid, *state[7:11])


def _options(base_kwargs: dict[str, float]) -> str:
    """`` (torque_margin 1)`` for the description of a base law with options ('' for the baseline's)."""
    return f" ({', '.join(f'{k} {v:g}' for k, v in base_kwargs.items())})" if base_kwargs else ""


def _compose(u_base: NDArray, residual: NDArray, scale: float, off: NDArray | None = None) -> NDArray[np.float32]:
    """``clip(u_base + scale * clip(residual, -1, 1), -1, 1)`` as float32; the base alone in the
    rows where ``off`` (n,) is True (a recovery plan flies, :meth:`EigenaxisBase.recovering`)."""
    r = np.clip(np.asarray(residual, dtype=np.float64), -1.0, 1.0)
    if off is not None:
        r = np.where(np.asarray(off, dtype=bool).reshape(-1, 1), 0.0, r)
    return np.clip(np.asarray(u_base, dtype=np.float64) + scale * r, -1.0, 1.0).astype(np.float32)


def _augment(obs: NDArray, u_base: NDArray) -> NDArray[np.float32]:
    return np.concatenate([np.asarray(obs, dtype=np.float32), np.asarray(u_base, dtype=np.float32)], axis=-1)


# -- training: the VecEnv wrapper -----------------------------------------------------------------
class ResidualVecEnv(VecEnvWrapper):
    """The training VecEnv seen by a residual agent: observation ``[obs, u_eig]``, action ``r`` in
    ``[-1, 1]^3``, env action ``clip(u_eig + scale r, -1, 1)`` (see the module docstring).

    ``base``: the :class:`EigenaxisBase` of the training env's config. Each sub-env is planned at
    its first observation: after :meth:`reset` and after every ``done`` (SB3 VecEnvs reset a done
    sub-env and return its next episode's first observation). ``terminal_observation`` in the
    infos gets the base action of the finished episode's plan at its last state, so that PPO's
    value bootstrap on time-limit truncation sees the training observation."""

    def __init__(self, venv: VecEnv, base: EigenaxisBase, scale: float = 1.0):
        inner = venv.observation_space
        if not isinstance(inner, gym.spaces.Box) or inner.shape != (base.obs_dim,):
            raise ValueError(f"the residual wrapper needs Box({base.obs_dim},) observations, got {inner}")
        obs_space = gym.spaces.Box(
            np.concatenate([inner.low, -np.ones(BASE_DIM)]).astype(np.float32),
            np.concatenate([inner.high, np.ones(BASE_DIM)]).astype(np.float32),
            dtype=np.float32,
        )
        act_space = gym.spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
        super().__init__(venv, observation_space=obs_space, action_space=act_space)
        self.base = base
        self.scale = float(check_residual({"scale": scale})["scale"])
        self._state: tuple | None = None
        self._u: NDArray | None = None
        self._obs: NDArray | None = None

    def reset(self):
        obs = self.venv.reset()
        self._state = self.base.start(obs, np.ones(self.num_envs, dtype=bool))
        self._u, self._obs = self.base.action(obs, self._state), obs
        return _augment(obs, self._u)

    def step_async(self, actions: NDArray) -> None:
        a = _compose(self._u, actions, self.scale, self.base.recovering(self._state))
        self.venv.step_async(a)
        self._state = self.base.advance(self._state, self._obs, a)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in np.flatnonzero(dones):
            final = infos[i].get("terminal_observation")
            if final is not None:
                one = self.base.start(final[None, :], np.zeros(1, bool), tuple(x[i : i + 1] for x in self._state))
                infos[i]["terminal_observation"] = _augment(final, self.base.action(final[None, :], one)[0])
        self._state = self.base.start(obs, np.asarray(dones, dtype=bool), self._state)
        self._u, self._obs = self.base.action(obs, self._state), obs
        return _augment(obs, self._u), rewards, dones, infos


# -- the network policy ---------------------------------------------------------------------------
class ResidualActorCriticPolicy(GainActorCriticPolicy):
    """PPO's ``MlpPolicy`` (with an optional ``action_gain``) for a residual agent.

    ``residual_base`` (one of :data:`BASES`) and ``residual_scale`` (in (0, 2]) are constructor
    arguments, so they are saved in the model zip and :func:`residual_of` reads them back; the
    action head (``action_net``) starts at zero weights and bias: the untrained agent's
    deterministic action is the base law's."""

    def __init__(
        self,
        *args: Any,
        residual_base: str = "eigenaxis",
        residual_scale: float = 1.0,
        residual_base_kwargs: dict[str, float] | None = None,
        **kwargs: Any,
    ):
        spec = check_residual({"base": residual_base, "scale": residual_scale, "base_kwargs": residual_base_kwargs})
        self.residual_base, self.residual_scale = spec["base"], spec["scale"]
        self.residual_base_kwargs = dict(spec.get("base_kwargs", {}))
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        import torch

        with torch.no_grad():
            self.action_net.weight.zero_()
            self.action_net.bias.zero_()

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(residual_base=self.residual_base, residual_scale=self.residual_scale)
        if self.residual_base_kwargs:
            data["residual_base_kwargs"] = dict(self.residual_base_kwargs)
        return data


def residual_of(model: Any) -> dict[str, Any] | None:
    """``{base, scale[, base_kwargs]}`` of a residual agent (an SB3 model or its policy), None for any other model."""
    policy = getattr(model, "policy", model)
    if not isinstance(policy, ResidualActorCriticPolicy):
        return None
    out = {"base": policy.residual_base, "scale": policy.residual_scale}
    if getattr(policy, "residual_base_kwargs", None):
        out["base_kwargs"] = dict(policy.residual_base_kwargs)
    return out


# -- scoring: the predict protocol ----------------------------------------------------------------
class ResidualPolicy:
    """A residual agent behind the ``predict`` protocol: ``net`` (anything with SB3's ``predict`` on the
    training observation ``[core obs, u_eig]``) on ``base`` (:class:`EigenaxisBase` of the env).

    ``indices``: the entries of the env's observation that make the network's core observation
    (:func:`agents.policies.observation_indices`; None: the whole observation). ``state`` is
    ``(*base state, net_state)`` (:class:`EigenaxisBase`); ``episode_start`` replans an env. Batched: ``(n, obs_dim)``
    observations, or one ``(obs_dim,)``."""

    rest_to_rest_only = True
    batched = True

    def __init__(
        self,
        net: Any,
        base: EigenaxisBase,
        scale: float = 1.0,
        indices: NDArray | None = None,
        mixes: tuple[Any, ...] = (),
    ):
        self.net = net
        self.base = base
        self.scale = float(check_residual({"scale": scale})["scale"])
        self.indices = None if indices is None else np.asarray(indices, dtype=np.intp)
        self.mixes = tuple(mixes)
        self.name = getattr(net, "name", "residual")

    def _core(self, obs: NDArray) -> NDArray:
        """The network's core observation: the env's entries at ``indices``, ``-1`` entries zero
        (a field the env lacks, e.g. wheel momenta on ideal torquers) or filled by the wheel mixes
        (:class:`agents.policies.WheelMix`: another wheel layout), as :class:`agents.policies.SlicedPolicy`."""
        if self.indices is None:
            return obs
        from agents.policies import sliced_observation

        return sliced_observation(obs, self.indices, self.mixes)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        if single:
            obs = obs[None, :]
        if obs.ndim != 2 or obs.shape[1] != self.base.obs_dim or not np.all(np.isfinite(obs)):
            raise ValueError(
                f"observation must be finite with shape ({self.base.obs_dim},) or (n_envs, {self.base.obs_dim}), "
                f"got {np.shape(observation)}"
            )
        n = obs.shape[0]
        if state is None:
            starts, base_state, net_state = np.ones(n, dtype=bool), None, None
        else:
            base_state, net_state = tuple(state[:-1]), state[-1]
            starts = (
                np.zeros(n, dtype=bool)
                if episode_start is None
                else np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-1), (n,)).copy()
            )
        base_state = self.base.start(obs, starts, base_state)
        u = self.base.action(obs, base_state)
        core = self._core(obs)
        r, net_state = self.net.predict(_augment(core, u), net_state, starts, deterministic)
        action = _compose(u, np.asarray(r).reshape(n, 3), self.scale, self.base.recovering(base_state))
        base_state = self.base.advance(base_state, obs, action)
        return (action[0] if single else action), (*base_state, net_state)


class ResidualAgent:
    """A residual agent not yet bound to an env: ``net`` (SB3 ``predict`` on ``[core obs, u_eig]``),
    ``scale``, and the core observation's ``layout`` (:func:`sc_attitude_env.envs.layout.observation_layout`
    of the training config; None: the env's observation is fed as is).

    :meth:`for_env` builds the :class:`ResidualPolicy` of an env: the base law from the env's public
    config (as the harness builds the ``eigenaxis`` baseline, so a perturbed scenario's law knows
    the nominal plant only), the network fed its training entries of the env's observation."""

    def __init__(
        self,
        net: Any,
        scale: float = 1.0,
        layout: Any = None,
        name: str = "residual",
        base_kwargs: dict[str, float] | None = None,
        wheels: tuple[Any, float] | None = None,
    ):
        self.net = net
        spec = check_residual({"scale": scale, "base_kwargs": base_kwargs})
        self.scale = spec["scale"]
        self.base_kwargs = dict(spec.get("base_kwargs", {}))
        self.layout = layout
        self.wheels = wheels
        self.name = name

    def for_env(self, env: Any) -> ResidualPolicy:
        """``wheels`` (the training wheels ``(axes (3, N), capacity)``, :func:`agents.policies.training_wheels`):
        on an env with other wheels the network's wheel momenta come through the body momentum
        (:class:`agents.policies.WheelMix`); on one without wheels they are zero."""
        from agents.policies import needs_wheel_mix, observation_indices, wheel_mixes
        from baselines.policy import env_config
        from sc_attitude_env.envs.layout import observation_layout

        base = EigenaxisBase.from_env(env, **self.base_kwargs)
        indices, mixes = None, ()
        if self.layout is not None:
            cfg = env_config(env)
            env_layout = observation_layout(cfg)
            remap = needs_wheel_mix(self.wheels, cfg)
            if env_layout != self.layout or remap:
                indices = observation_indices(self.layout, env_layout, remap)
                mixes = wheel_mixes(self.layout, env_layout, self.wheels, cfg) if remap else ()
        policy = ResidualPolicy(self.net, base, self.scale, indices, mixes)
        policy.name = self.name
        return policy

    def spec(self, **fields: Any) -> Any:
        """The harness's :class:`agents.policies.PolicySpec` of this agent (batched; rest-to-rest
        slews in the inertial frame only, like the ``eigenaxis`` baseline); ``fields`` override
        the spec's (``applies``, ``why_not``, ``kind``, ...)."""
        from agents.policies import PolicySpec
        from sc_attitude_env.envs.config import Frame

        def why_not(scenario: Any) -> str | None:
            if scenario.frame is not Frame.INERTIAL:
                return "a residual on the eigenaxis slew: defined for the inertial frame only"
            if not scenario.rest_to_rest:
                return "a residual on the eigenaxis slew: rest-to-rest slews only"
            return None

        kw = dict(
            name=self.name,
            build=lambda env, scenario: self.for_env(env),
            description=f"residual (scale {self.scale:g}) on the eigenaxis slew" + _options(self.base_kwargs),
            applies=lambda scenario: why_not(scenario) is None,
            kind="object",
            batched=True,
            why_not=why_not,
        )
        kw.update(fields)
        return PolicySpec(**kw)
