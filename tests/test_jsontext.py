"""reading.jsontext: indented JSON with chosen lists on one line, the same data as json.dumps."""

from __future__ import annotations

import json

from dusty_cli.reading.jsontext import json_text


def numbers(value: list[object]) -> bool:
    return all(isinstance(item, int) for item in value)


def test_every_chosen_list_is_on_one_line_and_the_data_is_unchanged():
    data = {"rows": [[i, i + 1, -1] for i in range(300)], "names": ["a", "b"], "nested": {"deep": [[7], ["x"]]}}
    text = json_text(data, one_line=numbers)
    assert json.loads(text) == data
    lines = text.splitlines()
    for i in range(300):
        assert f"    [{i}, {i + 1}, -1]," in lines or f"    [{i}, {i + 1}, -1]" in lines
    assert '    "a",' in lines  # a list not chosen is indented as usual
    assert "      [7]," in lines


def test_text_that_looks_like_a_marker_stays_as_written():
    data = {"\\u00000\\u0000": [1], "names": ["\\u00001\\u0000", '"\\u0000', "\u00e9"], "rows": [[1, 2]]}
    text = json_text(data, one_line=numbers)
    assert json.loads(text) == data
    assert "\u00e9" in text  # names as written, not escaped


def test_every_list_on_one_line_at_indent_one():
    data = {"q": [0.5] * 5, "rooms": ["a", "b"]}
    assert (
        json_text(data, indent=1, one_line=lambda value: True)
        == '{\n "q": [0.5, 0.5, 0.5, 0.5, 0.5],\n "rooms": ["a", "b"]\n}'
    )
