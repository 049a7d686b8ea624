"""Koopman MPC of paper eq. (MPC controller) as one sparse OSQP problem, built once.

Decision vector ``w = [z_0, ..., z_b, u_0, ..., u_{b-1}]`` (lifted states then
inputs). Constraint rows, in order:

1. ``z_0 = phi(x_0)`` (q rows; the only rows whose bounds change each step),
2. dynamics ``z_{k+1} - A z_k - B u_k = 0`` for k = 0..b-1 (b*q rows),
3. output bounds ``x_min <= C z_k <= x_max`` for k = 1..b (b rows; z_0 is measured),
4. input bounds ``u_min <= u_k <= u_max`` for k = 0..b-1 (b rows).

OSQP minimises ``1/2 w'Hw + f'w``: with ``H = blkdiag(C'PC, ..., C'P_bC, R I)`` and
``f = -x_ref P C'`` this is half the paper's cost minus a constant, so the
argmin is the paper's. The reference is constant (``run.x_ref``), so per step
only ``l, u`` of block 1 change. An adaptation rewrites the values of the
``-A, -B`` entries of block 2 with ``update(Ax=...)``: every entry of A and B is
stored structurally, zero or not, so the sparsity pattern never changes.
Warm start: the previous solution shifted by the steps elapsed since it.

Pure numerics: imports neither mujoco nor rerun.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

_SOLVED = osqp.SolverStatus.OSQP_SOLVED


@dataclass(frozen=True)
class MPCSolution:
    """One solve: ``ok`` only for OSQP status 'solved' with a finite solution."""

    ok: bool
    status: str
    u: np.ndarray  # (b,) optimal input sequence U*(.|k), m/s^2; NaN when not ok
    x_predicted: np.ndarray  # (b+1,) predicted outputs C z_k, 1/s; NaN when not ok
    iterations: int

    @property
    def first_input(self) -> float:
        """``U*(0|k)``, the input applied at the solve instant."""
        return float(self.u[0])


@dataclass(frozen=True)
class OSQPSettings:
    """The OSQP settings the controller uses (documented defaults, see ``MPCConfig``)."""

    eps_abs: float = 1e-4
    eps_rel: float = 1e-4
    max_iter: int = 400
    check_termination: int = 5
    polishing: bool = False
    scaling: int = 2
    use_public_api: bool = False

    def as_kwargs(self) -> dict:
        """Keyword arguments for ``osqp.OSQP.setup``."""
        return dict(
            eps_abs=self.eps_abs,
            eps_rel=self.eps_rel,
            max_iter=self.max_iter,
            check_termination=self.check_termination,
            polishing=self.polishing,
            scaling=self.scaling,
            warm_starting=True,
            verbose=False,
        )


class KoopmanMPC:
    """Paper eq. (MPC controller) over horizon b on ``z+ = A z + B u``, ``x = C z``."""

    def __init__(
        self,
        A: np.ndarray,  # noqa: N803 - the paper's names
        B: np.ndarray,  # noqa: N803
        C: np.ndarray,  # noqa: N803
        *,
        horizon: int,
        p_weight: float,
        p_terminal: float,
        r_weight: float,
        u_min: float,
        u_max: float,
        x_min: float,
        x_max: float,
        x_ref: float,
        settings: OSQPSettings | None = None,
    ):
        A, B, C = _check_model(A, B, C)
        if not isinstance(horizon, int) or horizon < 1:
            raise ValueError(f"mpc.horizon: must be an integer >= 1, got {horizon!r}")
        if not (u_min < u_max and x_min < x_max):
            raise ValueError("mpc bounds: need u_min < u_max and x_min < x_max")
        self.q_dim = A.shape[0]
        self.horizon = horizon
        self.C = C
        self.settings = settings or OSQPSettings()
        self._weights = (float(p_weight), float(p_terminal), float(r_weight))
        self._bounds = (float(u_min), float(u_max), float(x_min), float(x_max))
        self.x_ref = float(x_ref)

        q, b = self.q_dim, horizon
        self.n_var = (b + 1) * q + b
        self.n_con = q + b * q + 2 * b
        hessian = self._hessian()
        a_mat, self._a_data_base, self._a_param_pos, self._a_param_tag = self._constraints()
        self._a_data = self._a_data_base.copy()
        self._write_model_values(A, B)
        a_mat.data[:] = self._a_data
        self._l, self._u = self._bound_vectors()
        self._osqp = _Solver(
            hessian,
            self._gradient(),
            a_mat,
            self._l,
            self._u,
            self.settings.as_kwargs(),
            use_public_api=self.settings.use_public_api,
        )
        self._shift_index = self._build_shift_index()
        self.A = A.copy()
        self.B = B.copy()
        self._last_w: np.ndarray | None = None
        self._last_y: np.ndarray | None = None

    @classmethod
    def from_config(
        cls,
        mpc,
        A: np.ndarray,  # noqa: N803
        B: np.ndarray,  # noqa: N803
        C: np.ndarray,  # noqa: N803
        x_ref: float,
    ) -> KoopmanMPC:
        """Build from ``mjland.config.MPCConfig`` (weights, bounds, OSQP tolerances)."""
        return cls(
            A,
            B,
            C,
            horizon=mpc.horizon,
            p_weight=mpc.p_weight,
            p_terminal=mpc.p_terminal,
            r_weight=mpc.r_weight,
            u_min=mpc.u_min_mps2,
            u_max=mpc.u_max_mps2,
            x_min=mpc.x_min,
            x_max=mpc.x_max,
            x_ref=x_ref,
            settings=OSQPSettings(
                eps_abs=mpc.osqp_eps_abs,
                eps_rel=mpc.osqp_eps_rel,
                max_iter=mpc.osqp_max_iter,
                polishing=mpc.osqp_polishing,
                scaling=mpc.osqp_scaling,
            ),
        )

    # -- problem data ---------------------------------------------------------------

    def _zi(self, k: int) -> int:
        """Index of z_k's first entry in the decision vector."""
        return k * self.q_dim

    def _ui(self, k: int) -> int:
        """Index of u_k in the decision vector."""
        return (self.horizon + 1) * self.q_dim + k

    def _hessian(self) -> sp.csc_matrix:
        p_w, p_b, r_w = self._weights
        ctc = np.triu(self.C.T @ self.C)
        blocks = [p_w * ctc] * self.horizon + [p_b * ctc, r_w * np.eye(self.horizon)]
        return sp.csc_matrix(sp.block_diag(blocks, format="csc"))

    def _gradient(self) -> np.ndarray:
        p_w, p_b, _ = self._weights
        f = np.zeros(self.n_var)
        c = self.C[0]
        for k in range(self.horizon + 1):
            weight = p_b if k == self.horizon else p_w
            f[self._zi(k) : self._zi(k) + self.q_dim] = -self.x_ref * weight * c
        return f

    def _constraints(self):
        """Constraint matrix with every A, B entry stored; positions of those entries."""
        q, b = self.q_dim, self.horizon
        rows, cols, vals, tags = [], [], [], []

        def add(r, c, v, tag=-1):
            rows.append(r)
            cols.append(c)
            vals.append(v)
            tags.append(tag)

        for j in range(q):
            add(j, self._zi(0) + j, 1.0)
        for k in range(b):
            base = q + k * q
            for i in range(q):
                add(base + i, self._zi(k + 1) + i, 1.0)
                for j in range(q):
                    add(base + i, self._zi(k) + j, 0.0, i * q + j)
                add(base + i, self._ui(k), 0.0, q * q + i)
        c_nonzero = np.flatnonzero(self.C[0])
        for k in range(1, b + 1):
            r = q + b * q + (k - 1)
            for j in c_nonzero:
                add(r, self._zi(k) + j, float(self.C[0, j]))
        for k in range(b):
            add(q + b * q + b + k, self._ui(k), 1.0)

        rows, cols = np.asarray(rows), np.asarray(cols)
        vals, tags = np.asarray(vals, dtype=float), np.asarray(tags)
        order = np.lexsort((rows, cols))
        rows, cols, vals, tags = rows[order], cols[order], vals[order], tags[order]
        indptr = np.concatenate(([0], np.cumsum(np.bincount(cols, minlength=self.n_var))))
        mat = sp.csc_matrix((vals.copy(), rows, indptr), shape=(self.n_con, self.n_var))
        if mat.nnz != len(vals):
            raise AssertionError("constraint matrix lost structural entries")
        param_pos = np.flatnonzero(tags >= 0)
        return mat, vals, param_pos, tags[param_pos]

    def _bound_vectors(self):
        q, b = self.q_dim, self.horizon
        u_min, u_max, x_min, x_max = self._bounds
        lo = np.zeros(self.n_con)
        hi = np.zeros(self.n_con)
        out = slice(q + b * q, q + b * q + b)
        inp = slice(q + b * q + b, self.n_con)
        lo[out], hi[out] = x_min, x_max
        lo[inp], hi[inp] = u_min, u_max
        return lo, hi

    def _write_model_values(self, A, B):  # noqa: N803
        theta = np.concatenate((A.ravel(), B.ravel()))
        self._a_data[self._a_param_pos] = -theta[self._a_param_tag]

    # -- public operations ----------------------------------------------------------

    def update_model(self, A: np.ndarray, B: np.ndarray) -> None:  # noqa: N803
        """New values for A, B (an adaptation): ``update(Ax=...)``, same sparsity, no setup."""
        A, B, _ = _check_model(A, B, self.C, q=self.q_dim)
        self._write_model_values(A, B)
        self._osqp.update_matrix_values(self._a_data)
        self.A = A.copy()
        self.B = B.copy()

    def solve(self, z0: np.ndarray, shift: int = 1) -> MPCSolution:
        """Solve from lifted state z0; warm start = last good solution shifted by ``shift`` steps.

        Never raises on solver trouble: any non-'solved' status, a non-finite z0 or a
        non-finite solution gives ``ok=False`` with the status in words.
        """
        q, b = self.q_dim, self.horizon
        z0 = np.asarray(z0, dtype=float)
        if z0.shape != (q,) or not np.all(np.isfinite(z0)):
            return self._failed("non-finite or mis-shaped initial state", 0)
        self._l[:q] = z0
        self._u[:q] = z0
        try:
            self._osqp.update_bounds(self._l, self._u)
            if self._last_w is not None:
                w0, y0 = self._shifted_warm_start(z0, shift)
                self._osqp.warm_start(w0, y0)
            status_val, status, iterations, w, y = self._osqp.solve()
        except Exception as exc:  # noqa: BLE001 - a solver fault must never end the run
            self._last_w = self._last_y = None
            return self._failed(f"solver error: {exc!r}", 0)
        if status_val != _SOLVED or w is None or not np.all(np.isfinite(w)):
            self._last_w = self._last_y = None
            return self._failed(status, iterations)
        self._last_w, self._last_y = w, y
        u_seq = w[self._ui(0) : self._ui(0) + b]
        x_seq = w[: (b + 1) * q].reshape(b + 1, q) @ self.C[0]
        return MPCSolution(True, status, u_seq, x_seq, iterations)

    def _failed(self, status: str, iterations: int) -> MPCSolution:
        nan_u = np.full(self.horizon, np.nan)
        return MPCSolution(False, status, nan_u, np.full(self.horizon + 1, np.nan), iterations)

    def _shifted_warm_start(self, z0: np.ndarray, shift: int):
        """Previous primal/dual solution advanced by ``shift`` steps, tail padded with its last entry."""
        s = int(min(max(shift, 0), self.horizon))
        perm_w, perm_y = self._shift_index[s]
        w0 = self._last_w[perm_w]
        w0[: self.q_dim] = z0
        return w0, self._last_y[perm_y]

    def _build_shift_index(self):
        """Index arrays per shift s: entry k of each horizon block takes entry min(k+s, last)."""
        q, b = self.q_dim, self.horizon
        out = []
        for s in range(b + 1):
            zk = np.minimum(np.arange(b + 1) + s, b)
            uk = np.minimum(np.arange(b) + s, b - 1)
            perm_w = np.concatenate(
                ((zk[:, None] * q + np.arange(q)).ravel(), self._ui(0) + uk)
            )
            yk = np.minimum(np.arange(b) + s, b - 1)
            perm_y = np.concatenate(
                (
                    np.arange(q),
                    (q + yk[:, None] * q + np.arange(q)).ravel(),
                    q + b * q + yk,
                    q + b * q + b + yk,
                )
            )
            out.append((perm_w, perm_y))
        return out

    def reset_warm_start(self) -> None:
        """Forget the stored solution (next solve starts from OSQP's last iterate)."""
        self._last_w = self._last_y = None


class _Solver:
    """The four OSQP calls the MPC makes, on the compiled solver object when available.

    ``osqp.OSQP`` (1.x) delegates to an extension object ``._solver`` with
    ``update_data_vec``, ``update_data_mat``, ``warm_start``, ``solve``, ``info`` and
    ``solution``; the public wrapper adds about 30 us per step of Python bookkeeping
    (derivative cache, infinity clipping, a SimpleNamespace of the info), a third of
    the 0.1 ms budget. We call the extension object directly when it has exactly
    these members and fall back to the public API otherwise (``use_public_api``).
    """

    _RAW_MEMBERS = ("update_data_vec", "update_data_mat", "warm_start", "solve", "info", "solution")

    def __init__(self, P, q, A, l, u, settings: dict, use_public_api: bool = False):  # noqa: N803, E741
        self.public = osqp.OSQP()
        self.public.setup(P, q, A, l, u, **settings)
        raw = getattr(self.public, "_solver", None)
        ok = raw is not None and all(hasattr(raw, m) for m in self._RAW_MEMBERS)
        self.raw = raw if ok and not use_public_api else None

    @property
    def uses_raw(self) -> bool:
        """True when the extension object is called directly."""
        return self.raw is not None

    def update_bounds(self, l: np.ndarray, u: np.ndarray) -> None:  # noqa: E741
        """New constraint bounds (finite: the MPC's bounds are validated finite)."""
        if self.raw is not None:
            self.raw.update_data_vec(q=None, l=l, u=u)
        else:
            self.public.update(l=l, u=u)

    def update_matrix_values(self, a_data: np.ndarray) -> None:
        """New values of the constraint matrix at its existing nonzeros."""
        if self.raw is not None:
            self.raw.update_data_mat(P_x=None, P_i=None, A_x=a_data, A_i=None)
        else:
            self.public.update(Ax=a_data)

    def warm_start(self, x: np.ndarray, y: np.ndarray) -> None:
        """Primal and dual starting point of the next solve."""
        if self.raw is not None:
            self.raw.warm_start(x, y)
        else:
            self.public.warm_start(x=x, y=y)

    def solve(self):
        """``(status_val, status, iterations, x, y)``; x, y are fresh arrays."""
        if self.raw is not None:
            self.raw.solve()
            info, sol = self.raw.info, self.raw.solution
            return info.status_val, info.status, info.iter, sol.x, sol.y
        res = self.public.solve(raise_error=False)
        return res.info.status_val, res.info.status, res.info.iter, np.array(res.x), np.array(res.y)


def _check_model(A, B, C, q: int | None = None):  # noqa: N803
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1) if np.ndim(B) else np.asarray(B)
    C = np.asarray(C, dtype=float).reshape(1, -1)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"KoopmanMPC: A must be square (q, q), got shape {A.shape}")
    if q is not None and A.shape[0] != q:
        raise ValueError(f"KoopmanMPC: A must keep its shape ({q}, {q}), got {A.shape}")
    if B.shape != (A.shape[0], 1):
        raise ValueError(f"KoopmanMPC: B must be (q, 1) = ({A.shape[0]}, 1), got {B.shape}")
    if C.shape != (1, A.shape[0]):
        raise ValueError(f"KoopmanMPC: C must be (1, q) = (1, {A.shape[0]}), got {C.shape}")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError("KoopmanMPC: A and B must be finite")
    return A, B, C


__all__ = ["KoopmanMPC", "MPCSolution", "OSQPSettings"]
