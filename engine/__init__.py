"""Compiled MPC core: an SRD / SRD+a fluid with embedded spheroidal squirmers."""

__version__ = "0.1.0"
