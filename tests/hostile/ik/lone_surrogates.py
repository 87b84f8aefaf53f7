# expect: forward_kinematics\(\) raised ValueError: no \\udcff such angle
# expect: analytic_ik returned str
"""Text that cannot be written as UTF-8: an exception message and a returned string holding
lone surrogates (the grader once crashed writing the report, leaving no results at all)."""
from stub import *  # noqa: F401,F403

globals()["\udcff"] = lambda: None      # a function whose name cannot be encoded


def forward_kinematics(q, lengths):
    raise ValueError("no \udcff such angle")


def analytic_ik(target, lengths, elbow_up=True):
    return "elbow \ud800 up"


def distance_to_goal(q, lengths, target):
    raise KeyError({"\udfff": "\ud83d" * 5000})
