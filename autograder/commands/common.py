"""What several commands share: the one-line error, tables, printing a result."""
import shutil
import sys
import textwrap


class CliError(Exception):
    """Bad input: printed as one line, exit status 2."""


def table(rows, headers):
    widths = [max(len(str(r[i])) for r in rows + [headers]) for i in range(len(headers))]
    line = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()
    return "\n".join([line(headers), line(["-" * w for w in widths])] + [line(r) for r in rows])


def print_result(result, stream=sys.stdout):
    width = shutil.get_terminal_size((100, 20)).columns
    rows = []
    for e in result["scenarios"]:
        reason = textwrap.shorten(e["reason"], width=max(30, width - 50), placeholder=" ...")
        rows.append([e["name"], f"{e['score']:g}/{e['points']:g}", reason])
    print(table(rows, ["scenario", "score", "reason"]), file=stream)
    print(f"\ntotal: {result['score']:g}/{result['max_score']:g} ({result['status']})", file=stream)
