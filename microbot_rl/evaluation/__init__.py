"""Evaluation: every metric a table reports, each a named function under test."""
