"""Rotation log and exp, the SE(3) pose error and pose interpolation, batched over poses.

The pose error of a frame ``(R, p)`` against a target ``(R*, p*)`` is the 6-vector
``e = [p* − p; log(R* Rᵀ)]`` in the base frame [m; rad]: the position error and the rotation
vector of the residual rotation ``R* Rᵀ``. Rotating the frame at angular velocity ω (base
frame) changes ``log(R* Rᵀ)`` by ``−ω`` to first order in the error, so with the geometric
Jacobian ``J = [Jv; Jω]`` the Newton step of ``e(q) = 0`` solves ``J dq = e``.
"""

from __future__ import annotations

import numpy as np


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vectors ``θ a`` of rotation matrices, (..., 3, 3) -> (..., 3) [rad].

    The angle is ``atan2(|w|, (tr R − 1)/2)`` with ``w`` the axial vector of the skew part, so
    it is accurate for small angles (where ``arccos`` is not). Above π/2 the axis comes from
    the symmetric part ``(R + Rᵀ)/2 = cos θ I + (1 − cos θ) a aᵀ``, which stays well conditioned
    up to θ = π.
    """
    R = np.asarray(R, dtype=float)
    w = 0.5 * np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                        R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    s = np.linalg.norm(w, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(s, c)
    with np.errstate(divide="ignore", invalid="ignore"):
        small = np.where(s > 0.0, theta / s, 1.0)[..., None] * w
    big = c < 0.0
    if not np.any(big):
        return small
    Rb, cb, wb, tb = R[big], c[big], w[big], theta[big]
    S = 0.5 * (Rb + np.swapaxes(Rb, -1, -2)) - cb[:, None, None] * np.eye(3)
    k = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)
    col = S[np.arange(len(k)), :, k]  # column k of (1 − cos θ) a aᵀ: a_k (1 − cos θ) a
    a = col / np.linalg.norm(col, axis=-1, keepdims=True)
    a = np.where(np.sum(a * wb, axis=-1, keepdims=True) < 0.0, -a, a)
    out = small.copy()
    out[big] = tb[:, None] * a
    return out


def rotation_exp(phi: np.ndarray) -> np.ndarray:
    """Rotation matrices of rotation vectors (Rodrigues), (..., 3) -> (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    theta = np.linalg.norm(phi, axis=-1)
    K = np.zeros((*phi.shape[:-1], 3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -phi[..., 2], phi[..., 1], -phi[..., 0]
    K = K - np.swapaxes(K, -1, -2)
    t2 = theta * theta
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(theta > 0.0, np.sin(theta) / theta, 1.0)
        b = np.where(theta > 0.0, (1.0 - np.cos(theta)) / t2, 0.5)
    return np.eye(3) + a[..., None, None] * K + b[..., None, None] * (K @ K)


def pose_error(T: np.ndarray, T_target: np.ndarray) -> np.ndarray:
    """The SE(3) error ``[p* − p; log(R* Rᵀ)]`` of poses ``T`` against ``T_target`` (N, 6)."""
    dp = T_target[..., :3, 3] - T[..., :3, 3]
    dR = T_target[..., :3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2)
    return np.concatenate([dp, rotation_log(dR)], axis=-1)


def interpolate_pose(T0: np.ndarray, T1: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Poses on the way from ``T0`` to ``T1`` (4, 4): straight position, geodesic rotation.

    Args:
        T0: the pose at fraction 0.
        T1: the pose at fraction 1.
        fractions: where, (m,) in [0, 1] (0 is ``T0``).

    Returns:
        (m, 4, 4).
    """
    f = np.asarray(fractions, dtype=float)[:, None]
    phi = rotation_log(T1[:3, :3] @ T0[:3, :3].T)
    out = np.zeros((len(f), 4, 4))
    out[:, :3, :3] = rotation_exp(f * phi) @ T0[:3, :3]
    out[:, :3, 3] = (1.0 - f) * T0[:3, 3] + f * T1[:3, 3]
    out[:, 3, 3] = 1.0
    return out


__all__ = ["interpolate_pose", "pose_error", "rotation_exp", "rotation_log"]
