"""Least-squares solvers of the windowed adaptation law: ``E = [dA dB] R`` for ``[dA dB]``.

``errors`` (q, n) are the window's weighted prediction errors and ``regressors``
(p, n) its weighted regressor rows (lifted states, then the input last); both
solvers return the fitted correction (q, p) and the rank they used. Used by
``mjland.koopman.adaptation.law.WindowedAdaptation`` (its ``split`` picks one).

Choices made here, and why:

- The pseudo-inverse is truncated: singular values below ``rcond`` times the
  largest are dropped (untruncated, a 10-sample window of nearly constant noisy data
  drives the model away: docs/architecture.md, "Why the affine dictionary and a truncated
  update"). No matrix is inverted.
- ``state_first`` (the law's default ``split``) corrects B only with the input's
  part outside the span of the window's lifted states (Frisch-Waugh-Lovell; on an
  excited window it equals the joint least squares). A saturated or constant input
  is collinear with the constant observable, and the paper's min-norm split
  (``min_norm``) then moves B by the input's magnitude, and can flip its sign under
  a saturated input (measured in the MuJoCo landing: docs/tuning.md).

Pure numerics: imports neither mujoco nor rerun.
"""

from __future__ import annotations

import numpy as np


def min_norm(errors: np.ndarray, regressors: np.ndarray, rcond: float) -> tuple[np.ndarray, int]:
    """``errors @ pinv(regressors)``, truncated at ``rcond`` of the largest singular value."""
    u_svd, s, vt = np.linalg.svd(regressors, full_matrices=False)
    if s.size == 0 or not s[0] > 0.0:
        return np.zeros((errors.shape[0], regressors.shape[0])), 0
    rank = int(np.count_nonzero(s > rcond * s[0]))
    # Truncated right pseudo-inverse: regressors^+ = V_r S_r^-1 U_r^T.
    return (errors @ vt[:rank].T / s[:rank]) @ u_svd[:, :rank].T, rank


def state_first(errors: np.ndarray, regressors: np.ndarray, rcond: float) -> tuple[np.ndarray, int]:
    """Least squares with the lifted state first: dB only from the input's part outside span(z).

    Frisch-Waugh-Lovell: ``dB = E u_perp^T / |u_perp|^2`` with ``u_perp`` the input
    row minus its projection on the (truncated) row space of the lifted states,
    then ``dA = (E - dB u) Z^+``. On a well-excited window this is the joint
    least-squares answer; where the input follows the state (saturated, constant,
    or a feedback of it) B is not identifiable and is left as it is, instead of the
    min-norm split that moves B by the input's magnitude.
    """
    q = errors.shape[0]
    p = regressors.shape[0] - 1  # state regressors (all q, or a subset); the input is last
    z = regressors[:p]
    u = regressors[p]
    u_z, s_z, vt_z = np.linalg.svd(z, full_matrices=False)
    scale = max(float(s_z[0]) if s_z.size else 0.0, float(np.linalg.norm(u)))
    if not scale > 0.0:
        return np.zeros((q, p + 1)), 0
    rank_z = int(np.count_nonzero(s_z > rcond * scale))
    v_r = vt_z[:rank_z]  # (r, n): orthonormal basis of the kept row space of Z
    u_perp = u - (u @ v_r.T) @ v_r
    norm_perp = float(np.linalg.norm(u_perp))
    correction = np.zeros((q, p + 1))
    rank = rank_z
    if norm_perp > rcond * scale:
        correction[:, p] = errors @ u_perp / norm_perp**2
        rank += 1
    residual = errors - np.outer(correction[:, p], u)
    correction[:, :p] = (residual @ v_r.T / s_z[:rank_z]) @ u_z[:, :rank_z].T
    return correction, rank


__all__ = ["min_norm", "state_first"]
