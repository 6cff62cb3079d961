import io

from rich.console import Console

from conftest import APARTMENTS
from dusty_cli.apartment import load_apartment
from dusty_cli.policy import Policy
from dusty_cli.render import fitted_q_table, route_text, settings_text, training_json
from dusty_cli.settings import Settings
from dusty_cli.trainer import train


def console(width=100):
    return Console(file=io.StringIO(), width=width, color_system=None, highlight=False)


def seven_rooms_policy():
    apartment = load_apartment(APARTMENTS / "seven_rooms.yaml")
    settings = Settings()
    return Policy.from_training(apartment, train(apartment.rewards, settings), settings)


def rendered(out: Console, renderable) -> str:
    out.print(renderable)
    return out.file.getvalue()


def test_the_table_labels_rows_and_columns_with_room_names_and_marks_the_best_move():
    policy = seven_rooms_policy()
    text = rendered(console(), fitted_q_table(console(), policy))
    lines = text.splitlines()
    header = next(line for line in lines if "hallway" in line and "study" in line)
    assert header.split()[3:6] == ["hallway", "bathroom", "bedroom"]
    kitchen = next(line for line in lines if line.strip().startswith("kitchen"))
    assert kitchen.split()[1:] == ["·", "·", "·", "·", "0.9025*", "·", "·"]


def test_a_narrow_console_numbers_the_columns_instead_of_cutting_them():
    policy = seven_rooms_policy()
    narrow = console(width=76)
    text = rendered(narrow, fitted_q_table(narrow, policy))
    assert "6 study" in text and max(len(line) for line in text.splitlines()) <= 76
    assert "…" not in text


def test_route_text_names_ties_and_counts_moves():
    policy = seven_rooms_policy()
    rooms = policy.rooms
    assert route_text(policy, policy.route(rooms.index("children's room"))) == "children's room: already there (dusty room)"
    assert route_text(policy, policy.route(rooms.index("bedroom"))) == "bedroom → children's room (1 move)"
    living = route_text(policy, policy.route(rooms.index("living room")))
    assert living.startswith("living room → ") and "via study or bedroom" in living


def test_settings_line_shows_the_apartment_and_every_setting():
    line = settings_text(seven_rooms_policy(), 8)
    assert line == (
        "Seven-room test apartment: 7 rooms, 8 doors, dust in children's room | "
        "alpha=0.8 gamma=0.95 episodes=1000 max_steps=100 seed=0 epsilon=1"
    )


def test_training_json_lists_only_existing_moves_at_full_precision():
    policy = seven_rooms_policy()
    data = training_json(policy)
    assert set(data["q"]["kitchen"]) == {"living room"}
    assert data["routes"]["children's room"] == ["children's room"]
    assert data["routes"]["hallway"] == ["hallway", "bedroom", "children's room"]
    assert max(v for row in data["q"].values() for v in row.values()) == 1.0
    assert data["q"]["hallway"]["bedroom"] == float(policy.row(0)[2])
