"""Shared by the tools: TUM estimates against a sequence's ground truth (python3-numpy)."""
import sys

import numpy as np


def quat_to_matrix(q):  # x y z w
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def estimate_with_truth(est_file, seq_dir):
    """The TUM rows of est_file and, row for row, the ground-truth rows at their times
    (state_groundtruth_estimate0/data.csv: t_ns, p, q as w x y z, ...). Exits unless every
    estimated pose has a ground-truth row within 2 ms."""
    est = np.loadtxt(est_file, ndmin=2)
    gt = np.loadtxt(seq_dir + '/state_groundtruth_estimate0/data.csv', delimiter=',',
                    comments='#', ndmin=2)
    t_gt = gt[:, 0] * 1e-9
    idx = np.clip(np.searchsorted(t_gt, est[:, 0] - 1e-6), 0, len(t_gt) - 1)
    if np.max(np.abs(t_gt[idx] - est[:, 0])) > 0.002:
        sys.exit('no ground truth within 2 ms of some estimated pose')
    return est, gt[idx]


def umeyama(p_est, p_gt, with_scale):
    """Least-squares fit p_gt ~ c R (p_est - m_est) + m_gt (Umeyama 1991): R, c (1 unless
    with_scale), and the two centroids m_est, m_gt."""
    m_est, m_gt = p_est.mean(0), p_gt.mean(0)
    u, d, vt = np.linalg.svd((p_gt - m_gt).T @ (p_est - m_est))
    s = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[2, 2] = -1
    r = u @ s @ vt
    c = np.trace(np.diag(d) @ s) / np.sum((p_est - m_est) ** 2) if with_scale else 1.0
    return r, c, m_est, m_gt
