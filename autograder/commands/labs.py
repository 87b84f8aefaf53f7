"""`robograde labs`: each lab with its points and public/hidden scenario counts."""
from autograder.lab.discovery import all_lab_names, load_lab
from autograder.commands.common import table


def register(sub):
    p = sub.add_parser("labs", help="list the labs")
    p.add_argument("--names", action="store_true", help="lab names only, one a line")
    p.set_defaults(run=run)


def run(args):
    rows = []
    for name in all_lab_names():
        lab = load_lab(name)
        try:
            rows.append([name, lab.title, f"{lab.points():g}", len(lab.public_scenarios),
                         len(lab.hidden_scenarios)])
        except Exception as exc:  # a lab being written must not hide the others
            rows.append([name, f"(cannot load: {type(exc).__name__}: {exc})"[:70], "-", "-", "-"])
    if args.names:
        print("\n".join(r[0] for r in rows if r[2] != "-"))
    else:
        print(table(rows, ["lab", "title", "points", "public", "hidden"]))
