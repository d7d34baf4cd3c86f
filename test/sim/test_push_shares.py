"""The push grid in shares of m sqrt(g h): counts, the first fall, the unsafe runs."""

from mpc_walking.sim.push_shares import report, share_grid, ShareRun, SHARES
from mpc_walking.sim.push_trials import FREE
from mpc_walking.sim.robot_profile import load_robot


def test_the_grid_recovers_a_small_push_and_not_one_far_beyond_the_feet():
    # 0.2 of m sqrt(g h) (0.92 N s on the OP3-like robot) standing is held; 1.5 (a CoM
    # velocity of 1.5 sqrt(g h), a capture point 1.5 h away) is not.
    runs = share_grid(load_robot(None), FREE, ('forward',), True, 1, (0.2, 1.5), ('standing',))
    assert [(r.share, r.recovered) for r in runs] == [(0.2, True), (1.5, False)]
    assert all(r.unsafe_commands == 0 for r in runs)


def test_the_report_counts_each_case_and_names_its_first_fall():
    runs = [ShareRun('left', 'standing', s, ok, 0)
            for s, ok in ((0.2, True), (0.23, False), (0.26, True))]
    runs.append(ShareRun('left', 'single support', 0.2, False, 2))
    lines = report(runs, ('left',), ('standing', 'single support'))
    assert lines[1].split() == ['left', 'o.o', '2', '0.23', '.', '0', '0.20']
    assert lines[2:] == ['standing: 2 of 3 recovered', 'single support: 0 of 1 recovered',
                         'all: 2 of 4 recovered; runs with a NaN or out-of-limit joint '
                         'command: 1']
    assert len(SHARES) == 16 and SHARES[0] == 0.2 and SHARES[-1] == 0.65
