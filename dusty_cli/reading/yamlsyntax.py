"""YAML syntax errors in plain words, on the line where the mistake most likely is (for ``yamlread``)."""

from __future__ import annotations

import yaml


def explain(error: yaml.MarkedYAMLError, all_lines: list[str], where: str) -> str:
    """The message for a YAML syntax error in the text of ``all_lines`` (see ``yamlread.syntax_error``)."""
    at_mark = error.problem_mark or error.context_mark
    this = all_lines[at_mark.line] if at_mark and at_mark.line < len(all_lines) else ""
    if at_mark and this[at_mark.column : at_mark.column + 1] == "\t":
        return (
            f"{where}:{at_mark.line + 1}:{at_mark.column + 1}: a tab is used here, where YAML allows only spaces; "
            "replace the tab with spaces"
        )
    problem, context = error.problem or "", error.context or ""
    at = error.context_mark
    if "quoted scalar" in context and at is not None:
        quote = all_lines[at.line][at.column : at.column + 1] if at.line < len(all_lines) else '"'
        return (
            f"{where}:{at.line + 1}:{at.column + 1}: the quote {quote} here is never closed; "
            f"end the text with {quote} on the same line"
        )
    if ("flow sequence" in context or "flow mapping" in context) and at_mark is not None:
        opening, closing, what = ("[", "]", "list") if "sequence" in context else ("{", "}", "mapping")
        block = "each item on its own '- ' line" if what == "list" else "each key: value on its own line"
        if at is not None and at_mark is not None and at.line != at_mark.line:
            return (
                f"{where}:{at.line + 1}:{at.column + 1}: the '{opening}' here is never closed; "
                f"end the {what} with '{closing}' on this line (or put {block})"
            )
        return (
            f"{where}:{at_mark.line + 1}:{at_mark.column + 1}: a ',' or '{closing}' is missing before this; "
            f"separate the items of a {what} with ', ' and end it with '{closing}'"
        )
    if "simple key" in context and at is not None:
        return f"{where}:{at.line + 1}:{at.column + 1}: this line has no ':' after its key; write it as key: value"
    if at_mark is not None:
        indented = _indentation(problem, at_mark.line, all_lines, this, where)
        if indented is not None:
            return indented
        if problem.startswith("mapping values"):
            return (
                f"{where}:{at_mark.line + 1}:{at_mark.column + 1}: a second ':' on this line; write one key: value "
                "per line, and put a value that holds ': ' in quotes"
            )
    spot = f"{where}:{at_mark.line + 1}:{at_mark.column + 1}" if at_mark else where
    problem = " ".join((problem or context or "invalid YAML").split())
    if error.problem and error.context and at is not None and at is not at_mark:
        problem += f" ({context.strip()} at {at.line + 1}:{at.column + 1})"
    return f"{spot}: YAML syntax error: {problem}; fix the YAML at that place"


_BLOCK_PROBLEMS = (
    "did not find expected key",
    "did not find expected '-'",
    "expected <block end>",
    "mapping values are not allowed",
)


def _indentation(problem: str, at: int, all_lines: list[str], this: str, where: str) -> str | None:
    """A block mistake said as the line without ':' or the line indented unlike the one above, if it is one."""
    if not problem.startswith(_BLOCK_PROBLEMS):
        return None
    previous = next(
        (i for i in range(at - 1, -1, -1) if all_lines[i].strip() and not all_lines[i].lstrip().startswith("#")),
        None,
    )
    if previous is None:
        return None
    mine = len(this) - len(this.lstrip(" "))
    theirs = len(all_lines[previous]) - len(all_lines[previous].lstrip(" "))
    if problem.startswith("mapping values") and ":" not in all_lines[previous].split("#")[0] and mine == theirs:
        return f"{where}:{previous + 1}:{theirs + 1}: this line has no ':' after its key; write it as key: value"
    if mine != theirs and not (problem.startswith("mapping values") and at == previous):
        how = "more" if mine > theirs else "less"
        return (
            f"{where}:{at + 1}:{mine + 1}: this line is indented {how} than line {previous + 1} above "
            "it; indent the items of one list or mapping alike (nested ones further, always with spaces)"
        )
    return None
