"""Plotting helpers (matplotlib, Agg backend) for vigil's figures."""
