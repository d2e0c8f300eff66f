"""Moved: the DYNAP-SE1 emulator lives in `ringc.backends.dynapse1.emulator` since ringc 0.2.0
(it runs that backend's placement files and reads its hardware model, so it belongs to it)."""
raise ImportError("ringc.emulator moved to ringc.backends.dynapse1.emulator in ringc 0.2.0: "
                  "import from there (e.g. `from ringc.backends.dynapse1.emulator import Chip`)")
