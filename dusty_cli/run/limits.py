"""The sizes above which outputs leave things out, named in one place (no imports: the command
line's help reads them at start-up)."""

ROUTES_ROOMS = 1000
"""Above this many rooms, ``route`` lists routes from a few rooms only, unless every route is asked for
(``--routes all``)."""

ROUTES_JSON_ROOMS = 1000
"""Above this many rooms, ``train --json`` and ``solve --json`` leave out the full routes (``--routes all``
puts them back)."""

MAX_MATRIX_ROOMS = 1000
"""``show --json`` gives R as a list of lists up to this many rooms (a million cells), else null."""
