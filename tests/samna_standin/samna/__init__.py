"""A test-only stand-in for samna's DYNAP-SE1 API (samna's PyPI wheels are stubs that cannot
install here). Written from the documented data model (samna's "Classes and methods" page for
samna.dynapse1, INI's dynapse1utils / netgen and the paper group's scripts; sources in
docs/samna.md): the same class, field and method names, the documented ranges checked on every
write, and as strict as samna's C++ bindings (no field but the documented ones, an enum that is
not an int, a parameter map handed out as a copy), so a script that runs against it names only
what samna has. It does not emulate the chip: the model records what it was told (applied
configurations, parameter groups, the FPGA stimulus) and its sink returns the spikes a test puts
there."""
from . import device, dynapse1, graph  # noqa: F401  (samna's sub-modules)
from .graph import BasicSinkNode_dynapse1_dynapse1_event  # noqa: F401  (samna exposes it at the top)

__version__ = "0.17.0"      # the version the loader was written against (INI's dynap-se1 README pins 0.17)
