"""The unknowns (hardware/unknowns.py) read from and written into a Board: their values, a board
with some set, their status and the lines `ringc check --target BOARD` prints. Apart from the
table so that board.py, which checks its `fitted:` names against the table, imports no module
that imports it back."""
from __future__ import annotations

from .board import Board
from .unknowns import BY_NAME, UNKNOWNS, Unknown


def field_value(board: Board, path: str) -> float:
    """The board's value at a path: 'layout.x' and 'mismatch.x' read the field; 'bias_factors.B'
    reads B's factor (1 where the board lists none)."""
    section, key = path.split(".", 1)
    if section == "bias_factors":
        return float(board.bias_factors.get(key, 1.0))
    return float(getattr(getattr(board, section), key))


def value(board: Board, unknown: Unknown) -> float:
    """The unknown's value on this board: its first field's (the others move with it)."""
    return field_value(board, unknown.fields[0])


def with_values(board: Board, values: dict[str, float], name: str | None = None) -> Board:
    """A copy of `board` with each named unknown set (every one of its fields, scaled together
    so that fields that differed keep their ratio to the first)."""
    data = board.model_dump(mode="python")
    for unknown_name, new in values.items():
        unknown = BY_NAME[unknown_name]
        old = value(board, unknown)
        for path in unknown.fields:
            section, key = path.split(".", 1)
            current = field_value(board, path)
            scaled = new if old == 0 or path == unknown.fields[0] else current * new / old
            if section == "bias_factors":
                data["bias_factors"][key] = float(scaled)
            else:
                data[section][key] = float(scaled)
    if name is not None:
        data["name"] = name
    return type(board).model_validate(data)


def status(board: Board, unknown: Unknown) -> str:
    return "fitted" if unknown.name in board.fitted else unknown.status


def unknowns_lines(board: Board) -> list[str]:
    """`ringc check --target BOARD`: every unknown with its value, range and status (and a fitted
    one's uncertainty and source)."""
    lines = [f"board {board.name}: {len(UNKNOWNS)} numbers no source measures on silicon "
             f"({sum(status(board, u) == 'fitted' for u in UNKNOWNS)} fitted, "
             f"{sum(status(board, u) == 'assumed' for u in UNKNOWNS)} assumed, "
             f"{sum(status(board, u) == 'sourced' for u in UNKNOWNS)} sourced)"]
    for u in UNKNOWNS:
        fit = board.fitted.get(u.name)
        how = (f"fitted +- {fit.uncertainty:.2g} from {fit.source}" if fit is not None
               else f"{u.status}: {u.reason}")
        lines.append(f"  {u.name} = {value(board, u):.3g} (range {u.low:.3g}..{u.high:.3g}); {how}")
    return lines
