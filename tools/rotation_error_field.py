#!/usr/bin/env python3
"""Where does an estimate's rotation error come from? A regression over the flight.

Usage:
  tools/rotation_error_field.py EST.txt SEQDIR        (python3-numpy)

After an SE3 fit of the estimated positions to the true ones (Umeyama, no scale: the rotation
of a Sim3 fit is the same), the world-frame rotation error of each pose, e = Log(R_est R_true^T)
in degrees with its mean removed, is regressed per horizontal world axis on candidate causes:
the true tilt (as a rotation vector), the true position, velocity and acceleration. An R^2 near
1 names the cause. A tilt error that follows the true tilt exaggerates the accelerations the IMU
sees once gravity is removed, and so the scale the IMU fits (docs/BENCHMARKS.md, session 10);
one that follows the position is a bend of the map (session 11).

Then the height error after a Sim3 fit, regressed on x^2, y^2, xy, x, y: a map bent by a rotation
kappa * y about x has heights off by kappa y^2 / 2.
"""
import math
import sys

import numpy as np

from pose_files import estimate_with_truth, quat_to_matrix, umeyama


def log_rotation(r):
    angle = math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2)))
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return v * 0.5 if angle < 1e-9 else v * angle / (2 * math.sin(angle))


def regress(target, x):
    a = np.hstack([x, np.ones((len(x), 1))])
    coef = np.linalg.lstsq(a, target, rcond=None)[0]
    r2 = 1 - np.sum((target - a @ coef) ** 2) / np.sum((target - target.mean()) ** 2)
    return coef[:-1], r2


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    est, g = estimate_with_truth(sys.argv[1], sys.argv[2])
    t = est[:, 0]
    p_est, p_gt = est[:, 1:4], g[:, 1:4]

    r_align, _, _, m_gt = umeyama(p_est, p_gt, with_scale=False)
    r_est = [r_align @ quat_to_matrix(q) for q in est[:, 4:8]]
    r_gt = [quat_to_matrix(q) for q in g[:, [5, 6, 7, 4]]]
    e = np.degrees(np.array([log_rotation(a @ b.T) for a, b in zip(r_est, r_gt)]))
    e -= e.mean(0)
    up = np.array([r[:, 2] for r in r_gt])  # body z in the world
    # The rotation vector w that tilts z to `up`: up ~ z + w x z = (w_y, -w_x, 1).
    tilt = np.degrees(np.stack([-up[:, 1], up[:, 0]], 1))
    rel = p_gt[:, :2] - m_gt[:2]
    vel = np.gradient(p_gt, t, axis=0)[:, :2]
    acc = np.gradient(np.gradient(p_gt, t, axis=0), t, axis=0)[:, :2]
    print(f'rotation error std (deg): about x {e[:, 0].std():.4f}, y {e[:, 1].std():.4f}, '
          f'z {e[:, 2].std():.4f}; true tilt std {tilt[:, 0].std():.2f}, {tilt[:, 1].std():.2f}')
    for name, x, unit in (('true tilt', tilt, 'deg/deg'), ('position', rel, 'deg/m'),
                          ('velocity', vel, 'deg/(m/s)'), ('acceleration', acc, 'deg/(m/s^2)')):
        parts = []
        for k, axis in ((0, 'x'), (1, 'y')):
            coef, r2 = regress(e[:, k], x)
            parts.append(f'about {axis}: R^2 {r2:.2f}, coef ({coef[0]:+.2e}, {coef[1]:+.2e})')
        print(f'{name:12s} [{unit}] ' + '; '.join(parts))

    r_sim3, c, m_est, _ = umeyama(p_est, p_gt, with_scale=True)
    height_error = (c * (p_est - m_est) @ r_sim3.T + m_gt - p_gt)[:, 2]
    x, y = rel[:, 0], rel[:, 1]
    coef, r2 = regress(height_error, np.stack([x * x, y * y, x * y, x, y], 1))
    print(f'height error (Sim3 fit, m): x^2 {coef[0]:+.2e}, y^2 {coef[1]:+.2e}, xy {coef[2]:+.2e} '
          f'per m^2, x {coef[3]:+.2e}, y {coef[4]:+.2e}; R^2 {r2:.2f}')


if __name__ == '__main__':
    main()
