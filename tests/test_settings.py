import math

import pytest

from dusty_cli.errors import ApartmentError, SettingsError
from dusty_cli.model.settings import SETTING_NAMES, Settings, check_setting, describe, resolve


def test_defaults_are_the_articles():
    s = Settings()
    assert (s.alpha, s.gamma, s.episodes, s.max_steps, s.seed, s.epsilon) == (0.8, 0.95, 1000, 100, 0, 1.0)
    assert SETTING_NAMES[:5] == ("alpha", "gamma", "episodes", "max_steps", "seed")


@pytest.mark.parametrize(
    "name, good, bad",
    [
        ("alpha", [1, 0.5, 1e-9], [0, 1.01, -0.1, math.nan, math.inf, True, "0.5"]),
        ("gamma", [0, 0.999], [1, -0.01, math.nan]),
        ("episodes", [1, 10**7], [0, -3, 1.5, 2.0, True]),
        ("max_steps", [1], [0]),
        ("seed", [0, 2**70], [-1, 0.5]),
        ("epsilon", [0, 1, 0.3], [1.1, -0.1, -math.inf]),
        ("epsilon_decay", ["none", "linear", "exponential"], ["cubic", 1, None]),
        ("tol", [0.5], [0, 1]),
        ("check_every", [None, 1], [0, 1.5]),
        ("until_converged", [True, False], [1, "yes"]),
    ],
)
def test_each_setting_accepts_its_range_and_refuses_the_rest(name, good, bad):
    for value in good:
        assert check_setting(name, value) == value
    for value in bad:
        with pytest.raises(SettingsError, match=f"^{name} must be "):
            check_setting(name, value)


def test_ints_become_floats_where_a_number_is_expected():
    assert check_setting("alpha", 1) == 1.0 and isinstance(check_setting("alpha", 1), float)
    assert describe("gamma") == "a number in [0, 1)"


def test_flags_given_override_the_file_and_none_leaves_it_to_the_file():
    s = resolve({"alpha": 0.5, "gamma": None}, {"gamma": 0.9, "episodes": 7})
    assert (s.alpha, s.gamma, s.episodes, s.seed) == (0.5, 0.9, 7, 0)


PLACES = {"alpha": "f.yaml:3:10", "alpha_min": "f.yaml:4:14", "alpha_decay": "f.yaml:5:16"}
BAD_FILE = {"alpha": 0.5, "alpha_min": 0.9, "alpha_decay": "linear"}


def test_an_invalid_file_section_is_the_files_error_at_the_setting_to_change():
    with pytest.raises(ApartmentError) as raised:
        resolve({}, BAD_FILE, PLACES, "f.yaml")
    assert str(raised.value) == (
        "f.yaml:4:14: in 'training': alpha_min (0.9) must not exceed alpha (0.5) when alpha decays; "
        "change the file's training section"
    )


def test_a_flag_that_makes_the_file_valid_is_accepted():
    assert resolve({"alpha": 0.95}, BAD_FILE, PLACES, "f.yaml").alpha == 0.95


def test_a_flag_that_makes_a_valid_file_invalid_is_the_flags_error_with_exit_2():
    with pytest.raises(SettingsError) as raised:
        resolve({"alpha_min": 0.9}, {"alpha": 0.5, "alpha_decay": "linear"}, PLACES, "f.yaml")
    assert raised.value.exit_code == 2 and raised.value.settings[0] == "alpha_min"


def test_float_settings_hold_floats_whatever_was_typed():
    s = resolve({"epsilon": 1}, {"alpha": 1})
    assert type(s.epsilon) is float and type(s.alpha) is float and s.as_dict()["epsilon_decay"] == "none"


def test_a_floor_equal_to_the_start_is_allowed():
    assert Settings(alpha=0.5, alpha_min=0.5, alpha_decay="linear").alpha_min == 0.5


def test_cross_checks_hold():
    with pytest.raises(SettingsError, match=r"alpha_min \(0.9\) must not exceed alpha \(0.5\)"):
        Settings(alpha=0.5, alpha_min=0.9, alpha_decay="linear")
    with pytest.raises(SettingsError, match="above 0 for an exponential decay of epsilon"):
        Settings(epsilon_min=0.0, epsilon_decay="exponential")
    assert Settings(alpha=0.5, alpha_min=0.9).alpha_min == 0.9  # no decay: the floor is unused
