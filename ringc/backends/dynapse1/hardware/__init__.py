"""DYNAP-SE1 as data: the board (board.py), the routing rule (routing.py), the placement model
with its indexes (placement.py) and its file schema (placement_file.py)."""
