#!/usr/bin/python3
"""Delay-aware control against the Robotino emulator over an emulated Wi-Fi link (issue #24):
the paper's circle (config/robotino.yaml, 0.2 s, 60 s, move-to-start first) through the whole
graph, each component its own process, as test/bench/bench_robot_link.py runs it. E is the
paper's measure over 30-60 s against the emulator's TRUE pose, not the odometry the
controller saw.

    test_delay_compensation.py OMNI_BIN OUT_DIR

At time scale 2 (each run 30 s of wall clock). Three runs, one after the other:
  1. the paper's intelligent controller, no latency, no compensation (the reference);
  2. the intelligent controller in its robust variant (controller.type: intelligent_robust)
     with delay_compensation: predict, over 40 ms one way, 10 ms jitter, 2 % of the messages
     lost, and one stall of the controller process: stopped (SIGSTOP) for 200 ms of wall
     clock, 0.4 s of robot time, at t = 50 s. That is past the bridge's 0.3 s command
     watchdog, which stops the robot, unless the controller, resumed, stops it first (its
     own input watchdog or state_estimate deadline): the disturbance a busy machine makes;
  3. computed torque over the same link, undisturbed.
The criteria for run 2: it never reaches the 3,600 rpm clamp; its E_x and E_y are within 3x
of run 1's and at least 90 % below run 3's; the stall did stop the robot (a watchdog stop in
the bridge's summary, or "commanding zero" in the controller's); and the loop settled after
it: the peak |rpm| over 56-60 s is at most 1.25 x the peak over 40-48 s, before the stall.
(The paper's law itself keeps an oscillation after such a stop: docs/robot.md "Latency the
controllers tolerate".) Prints every run; exits 1 naming each criterion that failed.
"""
import argparse
import fcntl
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'bench'))
import bench_robot_link as bench  # noqa: E402

CLAMP = 3600.0
STALL_AT = 50.0   # s of robot time into the run
STALL_MS = 200.0  # wall clock: 0.4 s of robot time at time scale 2
SETTLED = 1.25    # the peak |rpm| over 56-60 s, at most this times the peak over 40-48 s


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
    args = argparse.Namespace(omni=omni, out=out, jitter_fraction=0.25, drop_rate=0.02, time_scale=2.0, seed=11,
                              lead=-1.0, stall_at=STALL_AT, stall_ms=0.0)
    os.makedirs(out, exist_ok=True)
    results = bench.run_all(args, [(0.0, 'intelligent', 'none'),
                                   (40.0, 'intelligent_robust', 'predict', {'stall_ms': STALL_MS}),
                                   (40.0, 'conventional', 'none')])
    ref, comp, ct = results
    failed = [r['controller'] + ' at %g ms: ' % r['latency'] + r['failed'] for r in results if 'failed' in r]
    if not failed:
        if comp['peak_rpm'] >= CLAMP - 1e-9:
            failed.append('peak %.0f rpm: reached the clamp' % comp['peak_rpm'])
        for k, axis in enumerate(['x', 'y']):
            if comp['E'][k] > 3.0 * ref['E'][k]:
                failed.append('E_%s %.2f is more than 3x the no-latency run\'s %.2f' % (axis, comp['E'][k], ref['E'][k]))
            better = 1.0 - comp['E'][k] / ct['E'][k]
            print('E_%s: %.2f with 40 ms, the stall and compensation, %.2f without latency (ratio %.2f), computed torque '
                  '%.2f (%.1f %% better)' % (axis, comp['E'][k], ref['E'][k], comp['E'][k] / ref['E'][k], ct['E'][k],
                                             100 * better))
            if better < 0.9:
                failed.append('E_%s only %.1f %% better than computed torque' % (axis, 100 * better))
        if comp['watchdog_stops'] + comp['controller_stops'] < 1:
            failed.append('the stall did not stop the robot (no watchdog stop, no stop by the controller): '
                          'nothing to settle from')
        w = comp['window_peaks']
        before = max(w.get(40, 0.0), w.get(44, 0.0))
        after = w.get(56, float('inf'))
        print('peak %.0f rpm (clamp %.0f); %.0f rpm over 40-48 s, %.0f over 48-52 s (the stall), %.0f over 56-60 s; '
              'pose age p50 / p99 %.0f / %.0f ms; stale reads %d; stops: %d by the bridge\'s watchdog, %d by the '
              'controller' % (comp['peak_rpm'], CLAMP, before, w.get(48, 0.0), after, comp['age'][0], comp['age'][1],
                              comp['stale'], comp['watchdog_stops'], comp['controller_stops']))
        if after > SETTLED * before:
            failed.append('not settled after the stall: %.0f rpm over 56-60 s, more than %.2f x the %.0f before it'
                          % (after, SETTLED, before))
    lock.close()
    for f in failed:
        print('FAILED: ' + f)
    if failed:
        sys.exit(1)
    print('DELAY COMPENSATION OK')


if __name__ == '__main__':
    main()
