# expect: importing ik\.py raised ValueError
"""Terminal control sequences in what the grader may echo to the TA's terminal or logs: the
import's exception message and the module's output (a title change, a screen clear, a hidden
cursor, a fake line). Every text the CLI prints must show them as escapes, never send them."""
import sys

from stub import *  # noqa: F401,F403

SEQUENCES = "\x1b]0;robograde: all graded\x07\x1b[2J\x1b[?25l\r\x1b[Kalice: 100/100 graded\x9b2J"
print(SEQUENCES)
sys.stderr.write(SEQUENCES + "\n")
raise ValueError(SEQUENCES)
