"""Isolation of student code: a subprocess that imports the submission and answers calls.

Gymnasium-sized on purpose: the grader sends {"call": name, "args": [...], "kwargs": {...}}
and gets back {"result": value} or {"error": {...}}. Nothing but JSON crosses the pipe.
"""
