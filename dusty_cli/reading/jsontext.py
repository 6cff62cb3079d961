"""JSON text as dusty writes it everywhere: indented, names as written, chosen lists on one line.

The policy file keeps each list on one line (short and readable at any size, and the lists go
through json's C encoder: an indented dump is pure Python, about 5x slower on the 400,000 values
of a 100,000-room policy); ``dusty show --json`` keeps each row of R on one line, like the
article's matrix; every other ``--json`` is plainly indented.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from typing import Any

_MARKER = re.compile(r'"\\u0000(\d+)\\u0000"')
"""A marker as ``json.dumps`` writes it: the string NUL, the list's number, NUL."""


def json_text(data: Any, indent: int = 2, one_line: Callable[[list[Any]], bool] | None = None) -> str:
    """``data`` as indented JSON; each list for which ``one_line`` is true is written on one line."""
    if one_line is None:
        return json.dumps(data, indent=indent, ensure_ascii=False)
    lists: list[str] = []

    def marked(value: Any) -> Any:
        if isinstance(value, dict):
            return {key: marked(item) for key, item in value.items()}
        if isinstance(value, list):
            if not one_line(value):
                return [marked(item) for item in value]
            lists.append(json.dumps(value, ensure_ascii=False))
            return f"\0{len(lists) - 1}\0"  # no name holds a control character: a marker stands only for its list
        return value

    text = json.dumps(marked(data), ensure_ascii=False, indent=indent)
    # One pass over the text, each marker replaced by its list: linear in the output, at any number of lists.
    return _MARKER.sub(lambda found: lists[int(found.group(1))], text)
