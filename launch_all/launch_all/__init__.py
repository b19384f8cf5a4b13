"""Launches the whole CSSR4Africa perception stack."""
