#!/usr/bin/python3
"""Delay-aware control against the Robotino emulator over an emulated Wi-Fi link (issue #24):
the paper's circle (config/robotino.yaml, 0.2 s, 60 s, move-to-start first) through the whole
graph, each component its own process, as test/bench/bench_robot_link.py runs it. E is the
paper's measure over 30-60 s against the emulator's TRUE pose, not the odometry the
controller saw.

    test_delay_compensation.py OMNI_BIN OUT_DIR

At time scale 2 (each run 30 s of wall clock). The emulator scales its link to robot time,
but the graph's own wall-clock stalls are magnified by the time scale: at 4, one stall of
47 ms on this 2-core VM was 188 ms of robot time, past the bridge's 0.3 s command watchdog
with the link's delay, and the run failed (docs/robot.md).

Three runs, one after the other:
  1. the intelligent controller, no latency, no compensation (the reference);
  2. the intelligent controller, 40 ms one way, 10 ms jitter, 2 % of the messages lost,
     controller.delay_compensation: predict;
  3. computed torque over the same link.
The criteria: run 2 never reaches the 3,600 rpm clamp, its E_x and E_y are within 3x of
run 1's, and at least 90 % below run 3's. Prints every run; exits 1 naming each criterion
that failed. Disabled in ctest while the criteria are not met reliably: one stall that trips the
bridge's command watchdog can start an oscillation that does not die out (docs/robot.md).
"""
import fcntl
import os
import sys
import types

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'bench'))
import bench_robot_link as bench  # noqa: E402

CLAMP = 3600.0


def claim_domain():
    """A DDS domain of this test's own, locked as test/support/domain.hpp locks them."""
    for i in range(131):
        domain = 100 + (os.getpid() + i) % 131
        f = open('/tmp/omni-test-domain-%d.lock' % domain, 'w')
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, f
        except OSError:
            f.close()
    sys.exit('no free DDS domain in 100-230')


def main():
    omni, out = sys.argv[1], sys.argv[2]
    domain, lock = claim_domain()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    args = types.SimpleNamespace(omni=omni, out=out, jitter_fraction=0.25, drop_rate=0.02, time_scale=2.0, seed=11,
                                 lead=-1.0)
    os.makedirs(out, exist_ok=True)
    ref, comp, ct = bench.run_all(args, [(0.0, 'intelligent', 'none'), (40.0, 'intelligent', 'predict'),
                                         (40.0, 'conventional', 'none')])
    failed = [r['controller'] + ' at %g ms: ' % r['latency'] + r['failed'] for r in (ref, comp, ct) if 'failed' in r]
    if not failed:
        if comp['peak_rpm'] >= CLAMP - 1e-9:
            failed.append('peak %.0f rpm: reached the clamp' % comp['peak_rpm'])
        for k, axis in enumerate(['x', 'y']):
            if comp['E'][k] > 3.0 * ref['E'][k]:
                failed.append('E_%s %.2f is more than 3x the no-latency run\'s %.2f' % (axis, comp['E'][k], ref['E'][k]))
            better = 1.0 - comp['E'][k] / ct['E'][k]
            print('E_%s: %.2f with 40 ms and compensation, %.2f without latency (ratio %.2f), computed torque %.2f '
                  '(%.1f %% better)' % (axis, comp['E'][k], ref['E'][k], comp['E'][k] / ref['E'][k], ct['E'][k], 100 * better))
            if better < 0.9:
                failed.append('E_%s only %.1f %% better than computed torque' % (axis, 100 * better))
        print('peak %.0f rpm (clamp %.0f); pose age p50 / p99 %.0f / %.0f ms; stale reads %d' % (
            comp['peak_rpm'], CLAMP, comp['age'][0], comp['age'][1], comp['stale']))
    lock.close()
    for f in failed:
        print('FAILED: ' + f)
    if failed:
        sys.exit(1)
    print('DELAY COMPENSATION OK')


if __name__ == '__main__':
    main()
