"""A phone moved during a drive: found from gravity, the log split there, the handling left out."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from phonelog import (
    MOVING_PLAN,
    STOPS_PLAN,
    TRAFFIC_PLAN,
    simulate_phone_drive,
    write_accel,
    write_gps_csv,
)
from roadfrf.cli.main import main
from roadfrf.field.phone_moves import HANDLING_MARGIN_S, MOVE_ANGLE_DEG, phone_moves
from roadfrf.io.tables import read_recording

pytestmark = pytest.mark.xdist_group("phone_moves")

TILT_DEG = (25.0, -40.0, 70.0)  # the phone's first tilt (simulate_phone_drive's default)
MOVED = (70.0, 3.0, (-10.0, 30.0, 20.0))  # picked up at 70 s, put back 3 s later, turned


def _log(drive):
    order = np.argsort(drive.phone_true_s)
    return drive.phone_true_s[order], drive.specific_force[:, order]


def _turn_deg(tilt_a, tilt_b) -> float:
    """Angle between gravity's directions in the phone's axes at two tilts (degrees)."""
    up = [
        Rotation.from_euler("xyz", tilt, degrees=True).inv().apply([0, 0, 1.0])
        for tilt in (tilt_a, tilt_b)
    ]
    return float(np.degrees(np.arccos(np.clip(np.dot(*up), -1.0, 1.0))))


@pytest.fixture(scope="module")
def moved():
    return simulate_phone_drive(MOVING_PLAN, seed=5, dropouts=0, moved=MOVED)


def test_a_move_is_found_with_its_handling(moved):
    (move,) = phone_moves(*_log(moved))
    t_move, handling_s, tilt = MOVED
    assert move.start_s <= t_move and move.end_s >= t_move + handling_s
    # the handling found is the true one, give or take a bin, and the margins
    assert move.start_s >= t_move - 1.0 - HANDLING_MARGIN_S
    assert move.end_s <= t_move + handling_s + 1.0 + HANDLING_MARGIN_S
    assert move.angle_deg == pytest.approx(_turn_deg(TILT_DEG, tilt), abs=2.0)  # 0.5 measured


@pytest.mark.parametrize(
    "options",
    [
        {"plan": MOVING_PLAN},
        {"plan": STOPS_PLAN},  # braking to a stop twice tilts the reading for seconds
        {"plan": TRAFFIC_PLAN},
        {"plan": MOVING_PLAN, "turn_deg_s": 30.0},  # swinging in a loose holder, +-29 degrees
        {"plan": MOVING_PLAN, "moved": (70.0, 3.0, (30.0, -45.0, 75.0))},  # a 7 degree nudge
    ],
    ids=["moving", "stops", "traffic", "swinging", "nudged"],
)
def test_no_move_where_the_phone_stays_or_barely_turns(options):
    if "moved" in options:
        assert _turn_deg(TILT_DEG, options["moved"][2]) < MOVE_ANGLE_DEG
    assert phone_moves(*_log(simulate_phone_drive(seed=5, dropouts=0, **options))) == []


def test_import_splits_the_drive_where_the_phone_was_moved(tmp_path, moved, capsys):
    write_accel(tmp_path / "accel.csv", moved)
    write_gps_csv(tmp_path / "gps.csv", moved)
    out = tmp_path / "drive.csv"
    assert main(["import", str(tmp_path / "accel.csv"), "--gps", str(tmp_path / "gps.csv"),
                 "--out", str(out)]) == 0  # fmt: skip
    err = capsys.readouterr().err
    said = [line for line in err.splitlines() if "the phone turned" in line]
    assert len(said) == 1 and said[0].startswith("roadfrf: warning: ")
    assert "split at gaps and moves into 2 recordings" in err
    parts = [read_recording(tmp_path / f"drive_{k}.csv") for k in (1, 2)]
    t_move, handling_s, _ = MOVED
    assert parts[0].time_s[-1] < t_move and parts[1].time_s[0] > t_move + handling_s
    # Each part's vertical is as good as a phone's that never moved (5 % noise): the
    # low-pass of gravity, left to follow the move, had 15 % error before it, 21 % after.
    for part in parts:
        truth = np.interp(part.time_s, moved.time_s, moved.body_m_s2)
        error = np.std(part.channels["body"] - truth) / np.std(truth)
        assert error < 0.06, error  # 0.052 measured, as the unmoved phone's
