"""Thin command-line entry points; each parses its config and calls one function below it."""
