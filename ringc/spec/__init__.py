"""Spec: pydantic models, units and YAML loading with located errors."""
from .loader import load_spec, parse_spec_text
from .models import Spec

__all__ = ["Spec", "load_spec", "parse_spec_text"]
