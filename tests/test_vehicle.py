"""Vehicle parameters, matrices and modes (roadfrf.model.vehicle)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from roadfrf.errors import InputError
from roadfrf.model.frf import contact_frf
from roadfrf.model.state_space import modes, state_space
from roadfrf.model.vehicle import (
    DERIVATIVE_ORDER,
    FullCar,
    HalfCar,
    QuarterCar,
    VehicleMatrices,
    derivative_order,
)

# Paper (Actuators 2021, 10(5), 89), Table 2: the half car's four undamped
# natural frequencies in Hz, printed to three decimals.
PAPER_TABLE2_HZ = [0.779, 0.974, 7.355, 9.006]

# method.md section 2, "reference values for the paper's car, from an
# independent implementation": |s| / 2 pi of the damped poles (Hz) and the
# damping ratios, printed to four decimals.
REFERENCE_DAMPED_HZ = [0.8043, 1.0263, 7.0503, 8.6425]
REFERENCE_DAMPING = [0.4714, 0.5998, 0.3048, 0.3709]


def half_printed_digit(decimals: int) -> float:
    """Largest rounding error of a value printed with ``decimals`` decimals."""
    return 0.5 * 10.0**-decimals


# --------------------------------------------------------------------------
# Half car: the paper's car


def test_paper_car_natural_frequencies_match_table_2():
    freq_hz = modes(HalfCar.paper().matrices()).natural_freq_hz
    assert_allclose(freq_hz, PAPER_TABLE2_HZ, rtol=0, atol=half_printed_digit(3))


def test_paper_car_damped_poles_match_reference():
    m = modes(HalfCar.paper().matrices())
    assert_allclose(m.damped_freq_hz, REFERENCE_DAMPED_HZ, rtol=0, atol=half_printed_digit(4))
    assert_allclose(m.damping_ratio, REFERENCE_DAMPING, rtol=0, atol=half_printed_digit(4))
    # The poles themselves: upper half plane, |s| and -Re(s)/|s| as reported.
    s = m.poles_rad_s
    assert np.all(s.imag > 0)
    assert_allclose(np.abs(s) / (2 * np.pi), m.damped_freq_hz, rtol=1e-14)
    assert_allclose(-s.real / np.abs(s), m.damping_ratio, rtol=1e-14)


def test_mode_shapes_are_mass_normalised():
    mat = HalfCar.paper().matrices()
    m = modes(mat)
    phi = m.shapes
    assert_allclose(phi.T @ mat.M @ phi, np.eye(4), rtol=0, atol=1e-12)
    omega2 = (2 * np.pi * m.natural_freq_hz) ** 2
    assert_allclose(phi.T @ mat.K @ phi, np.diag(omega2), rtol=0, atol=1e-9 * omega2.max())


def method_md_matrices(k1, k2, k3, k4, c1, c2, e1, e2):
    """K, C and Kt exactly as method.md section 2 prints them."""
    K = [
        [k1 + k2, k1 * e1 - k2 * e2, -k1, -k2],
        [k1 * e1 - k2 * e2, k1 * e1**2 + k2 * e2**2, -k1 * e1, k2 * e2],
        [-k1, -k1 * e1, k1 + k3, 0],
        [-k2, k2 * e2, 0, k2 + k4],
    ]
    C = [
        [c1 + c2, c1 * e1 - c2 * e2, -c1, -c2],
        [c1 * e1 - c2 * e2, c1 * e1**2 + c2 * e2**2, -c1 * e1, c2 * e2],
        [-c1, -c1 * e1, c1, 0],
        [-c2, c2 * e2, 0, c2],
    ]
    Kt = [[0, 0], [0, 0], [k3, 0], [0, k4]]
    return np.array(K, float), np.array(C, float), np.array(Kt, float)


def test_half_car_matrices_follow_method_md_pattern():
    # Every parameter distinct, so a swapped index cannot go unnoticed.
    car = HalfCar(
        body_mass_kg=900.0,
        pitch_inertia_kg_m2=1800.0,
        rear_axle_mass_kg=45.0,
        front_axle_mass_kg=55.0,
        rear_spring_n_m=21_000.0,
        front_spring_n_m=23_000.0,
        rear_tyre_n_m=190_000.0,
        front_tyre_n_m=210_000.0,
        rear_damper_n_s_m=1300.0,
        front_damper_n_s_m=1700.0,
        rear_distance_m=1.45,
        front_distance_m=1.15,
    )
    mat = car.matrices()
    K, C, Kt = method_md_matrices(
        21_000.0, 23_000.0, 190_000.0, 210_000.0, 1300.0, 1700.0, 1.45, 1.15
    )
    assert_allclose(mat.K, K, rtol=1e-15, atol=0)
    assert_allclose(mat.C, C, rtol=1e-15, atol=0)
    assert_allclose(mat.Kt, Kt, rtol=0, atol=0)
    assert_array_equal(mat.M, np.diag([900.0, 1800.0, 45.0, 55.0]))
    assert_array_equal(mat.Ct, np.zeros((4, 2)))
    assert car.wheelbase_m == pytest.approx(2.6, rel=1e-15)
    assert mat.contact_names == ("rear", "front")
    assert_array_equal(
        mat.output_matrix(), [[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    )  # paper Eq. 29


def test_paper_car_matrices_numbers():
    mat = HalfCar.paper().matrices()
    K, C, Kt = method_md_matrices(20e3, 20e3, 300e3, 300e3, 4000.0, 4000.0, 1.6, 1.6)
    assert_allclose(mat.K, K, rtol=1e-15, atol=1e-9)
    assert_allclose(mat.C, C, rtol=1e-15, atol=1e-12)
    assert_array_equal(mat.Kt, Kt)
    assert_array_equal(np.diag(mat.M), [1000.0, 4000.0, 100.0, 150.0])


def test_tyre_damping_enters_c_diagonal_and_ct():
    car = HalfCar(rear_tyre_damping_n_s_m=300.0, front_tyre_damping_n_s_m=200.0)
    mat = car.matrices()
    base = HalfCar().matrices()
    assert_allclose(mat.C - base.C, np.diag([0, 0, 300.0, 200.0]), rtol=0, atol=1e-12)
    assert_array_equal(mat.Ct, [[0, 0], [0, 0], [300.0, 0], [0, 200.0]])


def test_half_car_static_gain():
    # Quasi-statically the axles follow their own contact, the body the chord
    # between the contacts: bounce (e2 r1 + e1 r2) / L, pitch (r1 - r2) / L
    # (method.md sections 2 and 8; a body point x ahead of the centre moves u1 - x u2).
    e1, e2 = 1.2, 1.9
    G0 = HalfCar(rear_distance_m=e1, front_distance_m=e2).matrices().static_gain()
    L = e1 + e2
    expected = [[e2 / L, e1 / L], [1 / L, -1 / L], [1, 0], [0, 1]]
    assert_allclose(G0, expected, rtol=1e-12, atol=1e-14)


def test_matrices_are_read_only():
    mat = HalfCar.paper().matrices()
    with pytest.raises(ValueError):
        mat.K[0, 0] = 1.0


# --------------------------------------------------------------------------
# Quarter car and single DOF: closed forms


def test_quarter_car_natural_frequencies_closed_form():
    # det(K - w^2 M) = 0 for M = diag(ms, mu), K = [[ks, -ks], [-ks, ks + kt]]:
    # ms mu w^4 - (ms (ks + kt) + mu ks) w^2 + ks kt = 0, a quadratic in w^2.
    ms, mu, ks, kt = 250.0, 35.0, 20_000.0, 200_000.0
    a, b, c = ms * mu, -(ms * (ks + kt) + mu * ks), ks * kt
    disc = math.sqrt(b * b - 4 * a * c)
    w2 = sorted([(-b - disc) / (2 * a), (-b + disc) / (2 * a)])
    expected_hz = [math.sqrt(x) / (2 * math.pi) for x in w2]
    car = QuarterCar(
        sprung_mass_kg=ms, unsprung_mass_kg=mu, suspension_stiffness_n_m=ks, tyre_stiffness_n_m=kt
    )
    assert_allclose(modes(car.matrices()).natural_freq_hz, expected_hz, rtol=1e-12)
    # Close to the textbook estimates: body sqrt(ks kt / (ks + kt) / ms),
    # wheel sqrt((ks + kt) / mu).
    assert expected_hz[0] == pytest.approx(
        math.sqrt(ks * kt / (ks + kt) / ms) / (2 * math.pi), rel=0.02
    )
    assert expected_hz[1] == pytest.approx(math.sqrt((ks + kt) / mu) / (2 * math.pi), rel=0.03)


def test_quarter_car_matrices():
    car = QuarterCar(tyre_damping_n_s_m=50.0)
    mat = car.matrices()
    assert_array_equal(mat.M, np.diag([250.0, 35.0]))
    assert_array_equal(mat.K, [[20_000.0, -20_000.0], [-20_000.0, 220_000.0]])
    assert_array_equal(mat.C, [[1500.0, -1500.0], [-1500.0, 1550.0]])
    assert_array_equal(mat.Kt, [[0.0], [200_000.0]])
    assert_array_equal(mat.Ct, [[0.0], [50.0]])
    assert_allclose(mat.static_gain(), [[1.0], [1.0]], rtol=1e-14)


@pytest.mark.parametrize("zeta", [0.05, 0.5, 0.99])
def test_single_dof_damped_pole_closed_form(zeta):
    # m u'' + c u' + k u = 0: s = -zeta wn +- j wn sqrt(1 - zeta^2), |s| = wn.
    m, k = 2.0, 800.0
    wn = math.sqrt(k / m)
    c = 2 * zeta * math.sqrt(k * m)
    md = modes(VehicleMatrices(M=[[m]], C=[[c]], K=[[k]], Kt=[[k]]))
    assert_allclose(md.natural_freq_hz, [wn / (2 * math.pi)], rtol=1e-14)
    assert_allclose(md.damped_freq_hz, [wn / (2 * math.pi)], rtol=1e-12)
    assert_allclose(md.damping_ratio, [zeta], rtol=1e-10)
    assert_allclose(md.poles_rad_s, [complex(-zeta * wn, wn * math.sqrt(1 - zeta**2))], rtol=1e-12)


def test_overdamped_mode_reported_once_with_ratio_one():
    # Real poles s1 s2 = wn^2: reported once, by |s| = sqrt(s1 s2) = wn, ratio 1.
    m, k, zeta = 1.0, 100.0, 3.0
    c = 2 * zeta * math.sqrt(k * m)
    md = modes(VehicleMatrices(M=[[m]], C=[[c]], K=[[k]], Kt=[[k]]))
    assert md.damped_freq_hz.shape == (1,)
    assert_allclose(md.damped_freq_hz, [10.0 / (2 * math.pi)], rtol=1e-12)
    assert_array_equal(md.damping_ratio, [1.0])


# --------------------------------------------------------------------------
# Full car


def test_full_car_structure():
    car = FullCar()
    mat = car.matrices()
    assert mat.n_dof == 7 and mat.n_contact == 4
    for name in ("M", "K", "C"):
        A = getattr(mat, name)
        assert_allclose(A, A.T, rtol=0, atol=0, err_msg=name)
    assert np.linalg.eigvalsh(mat.M).min() > 0
    assert np.linalg.eigvalsh(mat.K).min() > 0
    assert set(mat.sensors) == {
        "body",
        "body_left",
        "body_right",
        "rear_left_axle",
        "rear_right_axle",
        "front_left_axle",
        "front_right_axle",
    }
    assert car.wheelbase_m == pytest.approx(2.6, rel=1e-15)


def test_full_car_static_gain_follows_planes():
    # A road displacement that is a plane z0 + x theta + y phi under the four
    # contacts moves the car rigidly, with no spring loaded. Coordinates as
    # FullCar's docstring defines them: a body point moves u1 + x u2 + y u3,
    # x = e1 at the rear axle and -e2 at the front, y = -track/2 on the left.
    car = FullCar()
    G0 = car.matrices().static_gain()
    e1, e2, h = car.rear_distance_m, car.front_distance_m, car.track_m / 2
    corners = np.array([(e1, -h), (e1, h), (-e2, -h), (-e2, h)])
    for z0, theta, phi in [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.3, -0.2, 0.7)]:
        r = z0 + corners[:, 0] * theta + corners[:, 1] * phi
        assert_allclose(G0 @ r, np.concatenate([[z0, theta, phi], r]), rtol=1e-12, atol=1e-12)
    # Rigid heave: the bounce row sums to 1, pitch and roll rows to 0.
    assert_allclose(G0.sum(axis=1), [1, 0, 0, 1, 1, 1, 1], rtol=0, atol=1e-12)


def test_full_car_warp_closed_form():
    # A warp (diagonal corners up, the others down) cannot be followed by a
    # rigid body: with equal corners the body stays still by symmetry and each
    # axle sits between road and body, at kt / (kt + ks) of its contact. So on
    # a full car an axle follows its own contact only for planar road motions.
    car = FullCar()
    warp = np.array([1.0, -1.0, -1.0, 1.0])
    u = car.matrices().static_gain() @ warp
    ratio = car.rear_tyre_n_m / (car.rear_tyre_n_m + car.rear_spring_n_m)
    assert_allclose(u[:3], 0.0, atol=1e-12)
    assert_allclose(u[3:], ratio * warp, rtol=1e-12)


# --------------------------------------------------------------------------
# Invalid parameters and user-supplied matrices


@pytest.mark.parametrize(
    "cls, field",
    [
        (QuarterCar, "sprung_mass_kg"),
        (QuarterCar, "tyre_stiffness_n_m"),
        (HalfCar, "body_mass_kg"),
        (HalfCar, "pitch_inertia_kg_m2"),
        (HalfCar, "rear_distance_m"),
        (FullCar, "roll_inertia_kg_m2"),
        (FullCar, "track_m"),
    ],
)
@pytest.mark.parametrize("value", [-1.0, 0.0, float("nan"), float("inf")])
def test_invalid_parameters_raise_input_error(cls, field, value):
    with pytest.raises(InputError, match=field):
        cls(**{field: value})


@pytest.mark.parametrize("value", [-1.0, float("nan")])
def test_tyre_damping_may_be_zero_but_not_negative_or_nan(value):
    HalfCar(rear_tyre_damping_n_s_m=0.0)
    with pytest.raises(InputError):
        HalfCar(rear_tyre_damping_n_s_m=value)
    with pytest.raises(InputError):
        QuarterCar(tyre_damping_n_s_m=value)


def test_user_matrices_accepted_and_equal_to_parameters():
    qc = QuarterCar()
    built = qc.matrices()
    user = VehicleMatrices(
        M=built.M.tolist(), C=built.C.tolist(), K=built.K.tolist(), Kt=built.Kt.tolist()
    )
    assert user.n_dof == 2 and user.n_contact == 1
    assert user.dof_names == ("u1", "u2") and user.contact_names == ("r1",)
    assert_array_equal(user.output_matrix(), np.eye(2))  # one sensor per DOF by default
    assert_array_equal(user.Ct, np.zeros((2, 1)))
    assert_allclose(modes(user).damped_freq_hz, modes(built).damped_freq_hz, rtol=1e-14)


GOOD = dict(M=np.eye(2), C=np.zeros((2, 2)), K=2 * np.eye(2), Kt=np.ones((2, 1)))


@pytest.mark.parametrize(
    "change",
    [
        {"M": np.eye(3)},
        {"M": np.ones((2, 3))},
        {"M": np.zeros((0, 0))},
        {"C": np.zeros((3, 3))},
        {"K": np.eye(2)[:, :1]},
        {"Kt": np.ones((3, 1))},
        {"Kt": np.ones(2)},
        {"Ct": np.ones((2, 2))},
        {"K": [[1.0, np.nan], [0.0, 1.0]]},
        {"M": [[1.0, 0.0], [0.0, np.inf]]},
        {"M": [[1.0, 0.0], [0.0, -1.0]]},  # not positive definite
        {"dof_names": ("a",)},
        {"contact_names": ("a", "b")},
        {"sensors": {"s": [1.0, 0.0, 0.0]}},
    ],
    ids=lambda c: next(iter(c)),
)
def test_user_matrices_validated(change):
    with pytest.raises(InputError):
        VehicleMatrices(**{**GOOD, **change})


def test_unknown_sensor_raises_input_error():
    with pytest.raises(InputError, match="wheel"):
        HalfCar.paper().matrices().output_matrix(["body", "wheel"])


# --------------------------------------------------------------------------
# First-order form


def tyre_damped_half_car() -> VehicleMatrices:
    return HalfCar(rear_tyre_damping_n_s_m=300.0, front_tyre_damping_n_s_m=200.0).matrices()


@pytest.mark.parametrize("state", ["velocity", "momentum"])
def test_state_space_realisations_have_the_model_frf(state):
    # Both realisations are the same system: C0 (sI - A)^-1 B applied to
    # w = [r, s r] is Hur(s) = (K + s C + s^2 M)^-1 (Kt + s Ct), and their
    # velocity and acceleration outputs are s Hur and s^2 Hur.
    mat = tyre_damped_half_car()
    system = state_space(mat, state)
    freq_hz = np.array([0.3, 1.0, 7.0, 25.0])
    n_x, n_c = system.A.shape[0], mat.n_contact
    Hur = contact_frf(mat, freq_hz)
    for quantity, order in DERIVATIVE_ORDER.items():
        Cy, Dy = system.output(np.eye(mat.n_dof), quantity)
        for i, f in enumerate(freq_hz):
            s = 2j * np.pi * f
            x = np.linalg.solve(s * np.eye(n_x) - system.A, system.B)  # per unit w
            H = (Cy @ x + Dy)[:, :n_c] + s * (Cy @ x + Dy)[:, n_c:]
            assert_allclose(H, s**order * Hur[:, :, i], rtol=1e-10, atol=1e-14)


def test_state_space_is_read_only_and_the_modes_use_it():
    mat = HalfCar.paper().matrices()
    system = state_space(mat)
    for name in ("A", "B", "velocity_x", "velocity_w", "mass_inv"):
        with pytest.raises(ValueError):
            getattr(system, name)[0, 0] = 1.0
    n = mat.n_dof
    assert_array_equal(system.A[:n], np.hstack([np.zeros((n, n)), np.eye(n)]))
    assert_allclose(system.A[n:, :n], -np.linalg.solve(mat.M, mat.K), rtol=1e-15)
    poles = np.linalg.eigvals(system.A)
    assert_allclose(np.sort_complex(modes(mat).poles_rad_s), np.sort_complex(poles[poles.imag > 0]))


def test_state_space_and_quantities_named_from_tables():
    assert DERIVATIVE_ORDER == {"displacement": 0, "velocity": 1, "acceleration": 2}
    assert [derivative_order(q) for q in DERIVATIVE_ORDER] == [0, 1, 2]
    with pytest.raises(
        InputError, match="jerk.*allowed: displacement, velocity, acceleration"
    ) as e:
        derivative_order("jerk")
    assert e.value.parameter == "quantity"
    with pytest.raises(InputError, match="allowed: velocity, momentum"):
        state_space(HalfCar.paper().matrices(), "position")
