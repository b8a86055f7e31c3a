"""The drag-coefficient scale k and the wind, jointly, from the estimated drag force at
several air velocities (docs/power.md, section 6 "A drag-coefficient error", derivation and
observability condition).

The estimator inverts its drag force with the model's coefficients c, so a true k c is
read as a wind error proportional to the air velocity; at one air velocity k and the wind
cannot be told apart. Over a window in which the vehicle's velocity changes while the
wind varies slowly (an attitude change alone does not help: in hover the force is
-k c o u |u| with u = -R^T w for every k with its own w), the force ``F_i = -k c_i u_i |u_i|`` (body axes x, y,
``u = R^T (v - w)``) fixes both. Taking the signed square root of each body force,

    y_i = -sgn(F_i) sqrt(|F_i| / c_i) = sqrt(k) u_i,

makes the model *linear* in a = sqrt(k) and b = a w:

    y_xy = a [R^T (v - w_z e3)]_xy - [R^T]_xy,xy b_xy,

solved by least squares with b piecewise constant over blocks (a wind that varies slowly)
and a shared a. The information on a after eliminating the winds (its Schur complement)
is zero in hover or at one constant velocity: k is then reported unobservable and held
at its prior. Runs once per plan on the logged series (Python, not the 1 kHz loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import rotation
from .._core import InvalidInputError

__all__ = ["DragScaleEstimator", "DragScaleFit", "fit_drag_scale"]


@dataclass
class DragScaleFit:
    """One fit of the drag-coefficient scale.

    scale: k used from now on (the posterior mean when observable, else the prior: 1 or
    the last observable fit's); scale_std: its one-sigma uncertainty (inf when never
    observed); observable: this window determined k (sigma of sqrt(k) at most max_std);
    raw_scale: the window's least-squares k before the prior (nan when unobservable or
    not positive); wind_mps: the fitted horizontal wind of the window's last block (ENU;
    the vertical part as given or fitted; nan when not fitted); samples: samples used; time_s: the
    window's end; reason: why it is unobservable ('' when observable)."""

    scale: float = 1.0
    scale_std: float = math.inf
    observable: bool = False
    raw_scale: float = math.nan
    wind_mps: np.ndarray = field(default_factory=lambda: np.full(3, math.nan))
    samples: int = 0
    time_s: float = math.nan
    reason: str = "no data"


def _check_series(name, a, n, cols) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    shape = (n,) if cols is None else (n, *cols)
    if a.shape != shape:
        msg = f"{name}: must have shape {shape}, got {a.shape}"
        raise InvalidInputError(msg)
    return a


def fit_drag_scale(
    time_s,
    velocity_mps,
    world_R_body,
    drag_force_n,
    drag_coeff_n_per_mps2,
    *,
    vertical_wind_mps: float | None = None,
    block_s: float = 4.0,
    force_floor_n: float = 0.3,
    correlation_time_s: float = 4.0,
    prior_std: float = 0.25,
    max_std: float = 0.3,
    prior_scale: float = 1.0,
) -> DragScaleFit:
    """Fit k (and the wind) to the drag force F (ENU, N) measured at velocities v (ENU,
    m/s) and attitudes R (N x 3 x 3, world_R_body) at times t (s), for the model's body
    coefficients c (N/(m/s)^2; only x, y are used: the body-z force also carries a weight
    error). The vertical wind enters the body x, y forces only through the tilt: it is
    vertical_wind_mps when given, else one more unknown shared by the whole window.

    Least squares in sqrt space (module docstring), one wind per block of block_s
    seconds; each residual weighted by |F| / (|F| + force_floor_n) (the square root is
    steep near zero force, where the estimate's own noise dominates). Samples whose force
    equals the previous sample's (an estimator dropout holds the estimate) are left out.
    The one-sigma uncertainty of a = sqrt(k) is s sqrt(n_c / I_a), s the residual RMS, I_a
    the information on a after eliminating the winds (Schur complement), n_c the samples
    per correlation_time_s (the residuals are the wind's gusts and its variation along the
    path, correlated over seconds). Observable when that sigma is at most max_std; then
    the posterior with the prior a ~ N(sqrt(prior_scale), prior_std^2) gives k, clipped
    to [0.25, 4]. Raises
    InvalidInputError for inconsistent shapes, a non-positive coefficient or a bad parameter."""
    t = np.asarray(time_s, dtype=float).reshape(-1)
    n = t.size
    v = _check_series("velocity_mps", velocity_mps, n, (3,))
    R = _check_series("world_R_body", world_R_body, n, (3, 3))
    F = _check_series("drag_force_n", drag_force_n, n, (3,))
    c = np.asarray(drag_coeff_n_per_mps2, dtype=float).reshape(-1)
    if c.size != 3 or not np.all(np.isfinite(c)) or np.any(c[:2] <= 0.0):
        msg = f"drag_coeff_n_per_mps2 = {c.tolist()}: body x and y coefficients must be finite and > 0"
        raise InvalidInputError(msg)
    for name, val, lo in (
        ("block_s", block_s, 0.0),
        ("correlation_time_s", correlation_time_s, 0.0),
        ("prior_std", prior_std, 0.0),
        ("max_std", max_std, 0.0),
        ("prior_scale", prior_scale, 0.0),
    ):
        if not (math.isfinite(val) and val > lo):
            msg = f"{name} = {val!r}: must be finite and > {lo:g}"
            raise InvalidInputError(msg)
    if not (math.isfinite(force_floor_n) and force_floor_n >= 0.0):
        msg = f"force_floor_n = {force_floor_n!r}: must be finite and >= 0"
        raise InvalidInputError(msg)
    prior = DragScaleFit(scale=prior_scale, time_s=float(t[-1]) if n else math.nan)
    ok = np.all(np.isfinite(v), axis=1) & np.all(np.isfinite(F), axis=1) & np.isfinite(t)
    ok &= np.all(np.isfinite(R.reshape(n, 9)), axis=1)
    ok[1:] &= ~np.all(F[1:] == F[:-1], axis=1)  # a held (dropped-out) estimate is not a measurement
    t, v, R, F = t[ok], v[ok], R[ok], F[ok]
    n = t.size
    prior.samples = n
    if n < 10:
        prior.reason = f"{n} samples"
        return prior
    RT = np.transpose(R, (0, 2, 1))
    FB = np.einsum("nij,nj->ni", RT, F)[:, :2]
    y = -np.sign(FB) * np.sqrt(np.abs(FB) / c[:2])
    wgt = np.abs(FB) / (np.abs(FB) + force_floor_n) if force_floor_n > 0.0 else np.ones_like(FB)
    vz = v.copy()
    if vertical_wind_mps is not None:
        vz[:, 2] -= float(vertical_wind_mps)
    vB = np.einsum("nij,nj->ni", RT, vz)[:, :2]
    nb = max(1, int(math.ceil((t[-1] - t[0]) / block_s - 1e-9)))
    blk = np.minimum(((t - t[0]) / block_s).astype(int), nb - 1)
    fit_z = vertical_wind_mps is None
    # The normal equations accumulated per block (the wind columns of one block are zero
    # outside it, so H is an arrowhead matrix): the same as forming the 2N x (1 + nz + 2 nb)
    # design matrix, without it. Weighted per row: alpha (the a column), zeta (the vertical
    # wind, seen through the tilt), beta_j (block wind j = x, y), Y (the data).
    alpha = wgt * vB
    beta = [wgt * -RT[:, :2, j] for j in range(2)]
    zeta = wgt * -RT[:, :2, 2]
    Y = wgt * y
    cols = [alpha, zeta] if fit_z else [alpha]  # the shared columns
    m = len(cols) + 2 * nb

    def bsum(q):  # per-block sums of a per-row product (N x 2) -> (nb,)
        return np.bincount(blk, weights=q.sum(axis=1), minlength=nb)

    H = np.zeros((m, m))
    g = np.zeros(m)
    for i_, ci in enumerate(cols):
        g[i_] = float(np.sum(ci * Y))
        for j_, cj in enumerate(cols):
            H[i_, j_] = float(np.sum(ci * cj))
        for j in range(2):
            H[i_, len(cols) + j :: 2] = bsum(ci * beta[j])
            H[len(cols) + j :: 2, i_] = H[i_, len(cols) + j :: 2]
    idx = len(cols) + 2 * np.arange(nb)
    for i in range(2):
        g[len(cols) + i :: 2] = bsum(beta[i] * Y)
        for j in range(2):
            H[idx + i, idx + j] = bsum(beta[i] * beta[j])
    scale_h = np.sqrt(np.maximum(np.diag(H), 1e-300))
    try:
        Hn = H / np.outer(scale_h, scale_h)  # equilibrated: the winds' blocks are well scaled
        x = np.linalg.solve(Hn + 1e-12 * np.eye(len(H)), g / scale_h) / scale_h
        # The information on a after eliminating the winds: the Schur complement of H_bb.
        Hbb = H[1:, 1:] + 1e-12 * np.diag(np.diag(H[1:, 1:]) + 1.0)
        info_a = float(H[0, 0] - H[0, 1:] @ np.linalg.solve(Hbb, H[1:, 0]))
    except np.linalg.LinAlgError:
        prior.reason = "singular normal equations"
        return prior
    fitted = x[0] * alpha + (x[1] * zeta if fit_z else 0.0)
    bx, by = x[len(cols) :: 2], x[len(cols) + 1 :: 2]
    fitted = fitted + bx[blk][:, None] * beta[0] + by[blk][:, None] * beta[1]
    res = (Y - fitted).reshape(-1)
    dof = max(1, res.size - x.size)
    s2 = float(res @ res) / dof
    rate = (n - 1) / max(t[-1] - t[0], 1e-9)
    n_c = max(1.0, rate * correlation_time_s)
    a = float(x[0])
    # Information relative to the a-column's own: below 1e-9 the velocity did not vary.
    if info_a <= 1e-9 * H[0, 0] or not math.isfinite(a):
        prior.reason = "the air velocity did not vary (hover or one constant velocity)"
        return prior
    sd_a = math.sqrt(s2 * n_c / info_a)  # Var(a) = s^2 [H^-1]_aa = s^2 / info_a, n_c per sample
    w_z = (float(x[1]) / a if a > 0.0 else math.nan) if fit_z else float(vertical_wind_mps)
    wind = np.array([x[-2] / a, x[-1] / a, w_z]) if a > 0.0 else np.full(3, math.nan)
    out = DragScaleFit(
        scale=prior_scale,
        raw_scale=a * a if a > 0.0 else math.nan,
        wind_mps=wind,
        samples=n,
        time_s=float(t[-1]),
    )
    if a <= 0.0 or sd_a > max_std:
        out.reason = (
            f"sigma of sqrt(k) {sd_a:.3g} > {max_std:g}: the air velocity varied too little"
            if a > 0.0
            else f"the fit's sqrt(k) = {a:.3g} is not positive"
        )
        return out
    a0 = math.sqrt(prior_scale)
    w_d, w_p = 1.0 / (sd_a * sd_a), 1.0 / (prior_std * prior_std)
    a_post = (a * w_d + a0 * w_p) / (w_d + w_p)
    sd_post = 1.0 / math.sqrt(w_d + w_p)
    out.scale = float(min(4.0, max(0.25, a_post * a_post)))
    out.scale_std = 2.0 * a_post * sd_post
    out.observable = True
    out.reason = ""
    return out


class DragScaleEstimator:
    """The mission's running drag-scale estimate: fit_drag_scale over the last window_s of
    the closed loop's log at each plan, the last observable fit held while a window is not
    informative (a hover: the coefficient does not change, the data just says nothing).

    The scale is the force's, k = c_true / c: the estimated force m_model s_hat is
    m_model / m_true = 1 + eps times the true one, so it is divided by 1 + eps_hat (the
    estimator's weight error at the fit) before the fit; the estimator's wind inversion
    already uses the true-mass estimate, so the wind that explains the measured drag with
    k c is v0 - (v0 - w_hat) / sqrt(k).

    Thread safety: not safe to share across threads (one per mission, updated by its
    supervisor)."""

    def __init__(
        self,
        drag_coeff_n_per_mps2,
        *,
        window_s: float = 60.0,
        settle_s: float = 1.5,
        vertical_wind: str = "estimate",
        **fit_kwargs,
    ):
        if vertical_wind not in ("estimate", "zero", "fit"):
            msg = f"vertical_wind = {vertical_wind!r}: must be 'estimate', 'zero' or 'fit'"
            raise InvalidInputError(msg)
        self.vertical_wind = vertical_wind
        if not (math.isfinite(window_s) and window_s > 0.0):
            msg = f"window_s = {window_s!r}: must be finite and > 0"
            raise InvalidInputError(msg)
        if not (math.isfinite(settle_s) and settle_s >= 0.0):
            msg = f"settle_s = {settle_s!r}: must be finite and >= 0"
            raise InvalidInputError(msg)
        self.coeff = np.asarray(drag_coeff_n_per_mps2, dtype=float).copy()
        self.window_s = float(window_s)
        self.settle_s = float(settle_s)  # the estimator's start-up transient, left out
        self.fit_kwargs = fit_kwargs
        self.current = DragScaleFit()
        self.history: list = []  # every fit, in time order

    @property
    def scale(self) -> float:
        return float(self.current.scale)

    def update_from_log(self, log: dict, t_s: float, weight_error_ratio: float = 0.0) -> DragScaleFit:
        """Fit on the log's samples in [max(settle_s, t_s - window_s), t_s], the force
        divided by 1 + weight_error_ratio (eps_hat = m_model / m_true - 1); the vertical
        wind is the window's mean estimated one (vertical_wind 'estimate'), zero ('zero')
        or fitted ('fit')."""
        if not (math.isfinite(weight_error_ratio) and weight_error_ratio > -1.0):
            msg = f"weight_error_ratio = {weight_error_ratio!r}: must be finite and > -1"
            raise InvalidInputError(msg)
        t = np.asarray(log["time"], dtype=float)
        lo = max(self.settle_s, t_s - self.window_s)
        k = (t >= lo) & (t <= t_s + 1e-9)
        if np.count_nonzero(k) < 10:
            fit = DragScaleFit(scale=self.current.scale, scale_std=self.current.scale_std, time_s=t_s)
            fit.reason = f"{int(np.count_nonzero(k))} samples"
        else:
            euler = np.asarray(log["euler"], dtype=float)[k]
            R = np.asarray(rotation.rotation_from_euler(euler)).reshape(-1, 3, 3)
            wz = None
            if self.vertical_wind == "estimate":
                wz = float(np.mean(np.asarray(log["wind_hat"], dtype=float)[k, 2]))
            elif self.vertical_wind == "zero":
                wz = 0.0
            prior = self.current if self.current.observable or math.isfinite(self.current.scale_std) else None
            fit = fit_drag_scale(
                t[k],
                np.asarray(log["velocity"], dtype=float)[k],
                R,
                np.asarray(log["drag_force_hat_n"], dtype=float)[k] / (1.0 + weight_error_ratio),
                self.coeff,
                vertical_wind_mps=wz,
                **self.fit_kwargs,
            )
            if not fit.observable and prior is not None:
                fit.scale, fit.scale_std = prior.scale, prior.scale_std
        self.history.append(fit)
        if fit.observable or not math.isfinite(self.current.scale_std):
            self.current = fit
        return fit

    def update(self, loop, t_s: float) -> DragScaleFit:
        """update_from_log with the loop's log so far and its current weight error."""
        return self.update_from_log(loop.log(), t_s, float(loop.weight_error_ratio))
