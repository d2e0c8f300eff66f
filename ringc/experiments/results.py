"""Moved to `ringc.results` in ringc 0.2.0 (a layer both the Brian2 study and the chip experiments use);
this old path keeps working, with a DeprecationWarning."""
import warnings

from ..results import *  # noqa: F401, F403

warnings.warn("ringc.experiments.results moved to ringc.results in ringc 0.2.0; import it from there",
              DeprecationWarning, stacklevel=2)
