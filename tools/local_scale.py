#!/usr/bin/env python3
"""Local scale of an estimated trajectory along the flight (python3-numpy).

Usage:
  tools/local_scale.py EST.txt SEQDIR [BASELINE_S [BIN_S]]

For every pose of EST.txt (TUM; a run's keyframes.txt) and the pose BASELINE_S seconds later
(default 5), the ratio of the estimated distance to the true one (the ground truth of
SEQDIR/state_groundtruth_estimate0/data.csv, interpolated at the poses' times); pairs less than
1 m apart are skipped. Prints the median ratio minus 1, in percent, per BIN_S seconds of flight
(default 10). No alignment is needed: distances do not depend on the frame. A single Sim3 fit
hides a map whose scale changes along the way; this shows it: a map bent by the VI local BA
read +0.9 % for the first minute and -2.2 % later on (docs/BENCHMARKS.md, session 10).
"""
import sys

import numpy as np


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    est = np.loadtxt(sys.argv[1], ndmin=2)
    seq = sys.argv[2]
    baseline_s = float(sys.argv[3]) if len(sys.argv) > 3 else 5.0
    bin_s = float(sys.argv[4]) if len(sys.argv) > 4 else 10.0
    gt = np.loadtxt(seq + '/state_groundtruth_estimate0/data.csv', delimiter=',', comments='#')
    t_gt = gt[:, 0] * 1e-9
    t = est[:, 0]
    p = est[:, 1:4]
    p_gt = np.array([np.interp(t, t_gt, gt[:, 1 + k]) for k in range(3)]).T
    pairs = []
    for i in range(len(t)):
        j = np.searchsorted(t, t[i] + baseline_s)
        if j >= len(t):
            break
        true_distance = np.linalg.norm(p_gt[j] - p_gt[i])
        if true_distance < 1.0:
            continue
        pairs.append((t[i] - t[0], np.linalg.norm(p[j] - p[i]) / true_distance))
    if not pairs:
        sys.exit('no pose pairs 1 m or more apart')
    pairs = np.array(pairs)
    line = []
    for start in np.arange(0.0, pairs[-1, 0] + bin_s, bin_s):
        inside = (pairs[:, 0] >= start) & (pairs[:, 0] < start + bin_s)
        if inside.any():
            line.append(f'{int(start)}:{(np.median(pairs[inside, 1]) - 1) * 100:+.1f}')
    print(f'local scale error (%) over {baseline_s:g} s baselines, per {bin_s:g} s of flight:')
    print(' '.join(line))


if __name__ == '__main__':
    main()
