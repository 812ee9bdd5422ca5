#!/usr/bin/env python3
"""Tilt amplitude of an estimated trajectory against the ground truth, and hybrid trajectories.

Usage:
  tools/tilt_check.py EST.txt SEQDIR                 # tilt slopes, also of tilt changes
                                                     # over lags of 0.5-30 s (python3-numpy)
  tools/tilt_check.py EST.txt SEQDIR --hybrid MODE OUT.txt

The tilt check regresses the body-frame up axis (R_w_b^T z) of the estimate on the ground
truth's, per horizontal body axis: a slope above 1 means the estimate exaggerates roll and
pitch. The IMU then sees gravity-compensated accelerations that much too large, and fits a
map that much too large (docs/BENCHMARKS.md, session 7).

MODE mixes the estimate (after an SE3 fit of its positions to the ground truth) with the
ground truth at the same times, for `panoair imufit --poses OUT.txt`:
  estpos_gtrot   estimated positions, true rotations
  gtpos_estrot   true positions, estimated rotations
  gtpos_esttilt  true positions, true yaw with the estimated tilt
"""
import math
import sys

import numpy as np

from pose_files import estimate_with_truth, quat_to_matrix, umeyama


def matrix_to_quat(m):  # x y z w
    w = math.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
    return np.array([x, y, z, w])


def yaw_rotation(m):
    a = math.atan2(m[1, 0], m[0, 0])
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def main():
    est, g = estimate_with_truth(sys.argv[1], sys.argv[2])
    # SE3 fit of the estimated positions to the true ones (Umeyama, no scale).
    p_est, p_gt = est[:, 1:4], g[:, 1:4]
    r_align, _, m_est, m_gt = umeyama(p_est, p_gt, with_scale=False)
    p_est_aligned = (p_est - m_est) @ r_align.T + m_gt
    r_est = [r_align @ quat_to_matrix(q) for q in est[:, 4:8]]
    r_gt = [quat_to_matrix(q) for q in g[:, [5, 6, 7, 4]]]

    if len(sys.argv) >= 5 and sys.argv[3] == '--hybrid':
        mode, out = sys.argv[4], sys.argv[5]
        with open(out, 'w') as f:
            for i, row in enumerate(est):
                p = p_est_aligned[i] if mode == 'estpos_gtrot' else p_gt[i]
                if mode == 'estpos_gtrot':
                    r = r_gt[i]
                elif mode == 'gtpos_estrot':
                    r = r_est[i]
                elif mode == 'gtpos_esttilt':
                    r = yaw_rotation(r_gt[i]) @ (yaw_rotation(r_est[i]).T @ r_est[i])
                else:
                    sys.exit('unknown mode ' + mode)
                q = matrix_to_quat(r)
                f.write(f'{row[0]:.9f} {p[0]:.6f} {p[1]:.6f} {p[2]:.6f} '
                        f'{q[0]:.9f} {q[1]:.9f} {q[2]:.9f} {q[3]:.9f}\n')
        return

    up = np.array([0.0, 0.0, 1.0])
    up_est = np.array([r.T @ up for r in r_est])
    up_gt = np.array([r.T @ up for r in r_gt])
    for axis, name in ((0, 'x'), (1, 'y')):
        x, y = up_gt[:, axis], up_est[:, axis]
        a = np.vstack([x, np.ones_like(x)]).T
        slope, offset = np.linalg.lstsq(a, y, rcond=None)[0]
        resid = np.std(y - slope * x - offset)
        print(f'body {name}: tilt slope {slope:.5f}, offset {math.degrees(offset):.4f} deg, '
              f'true spread {math.degrees(x.std()):.2f} deg, residual {math.degrees(resid):.4f} deg')
    # The same regression on tilt changes over a lag: a slope above 1 at short lags means the
    # estimate exaggerates each tilt change (a local bias; on seq02 x0.8 the VI run shows one,
    # the monocular run none: docs/BENCHMARKS.md, session 8), one that grows with the lag means
    # a slow drift of the tilt that happens to follow the flight's turns.
    t = est[:, 0]
    for lag in (0.5, 1.0, 2.0, 5.0, 10.0, 30.0):
        j = np.searchsorted(t, t + lag)
        ok = j < len(t)
        i, j = np.nonzero(ok)[0], j[ok]
        ok = np.abs(t[j] - t[i] - lag) < 0.5 * lag
        i, j = i[ok], j[ok]
        if len(i) < 20:
            continue
        slopes = []
        for axis in (0, 1):
            x = up_gt[j, axis] - up_gt[i, axis]
            y = up_est[j, axis] - up_est[i, axis]
            slopes.append(float(x @ y / (x @ x)))
        print(f'lag {lag:4.1f} s: change slopes x {slopes[0]:.5f}, y {slopes[1]:.5f} ({len(i)} pairs)')


if __name__ == '__main__':
    main()
