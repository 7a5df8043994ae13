"""Exports of twistbeam models to other tools (ADAMS/Solver dataset)."""
