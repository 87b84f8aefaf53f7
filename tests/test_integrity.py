"""Grade integrity (issue 20): hidden cases follow the graded code, so what a submission learns
in one run cannot be answered in the next, and equal code gets an equal grade under any name."""
import json
import re
from pathlib import Path

import pytest

from autograder.lab.discovery import load_lab
from autograder.grade.pipeline import grade_submission

ROOT = Path(__file__).resolve().parent.parent
SECRET = "integrity-test-secret-0123456789"
HIDDEN_FK = "hidden_forward_kinematics"

SPY = '''
import json


def forward_kinematics(q, lengths):
    print("FK", json.dumps([list(map(float, q)), list(map(float, lengths))]))
    return [0.0, 0.0]
'''

LOOKUP = '''
import json

TABLE = json.loads({table!r})


def forward_kinematics(q, lengths):
    key = json.dumps([list(map(float, q)), list(map(float, lengths))])
    return TABLE.get(key, [0.0, 0.0])
'''


def submission(tmp_path, name, fk_code):
    """The reference ik.py with forward_kinematics replaced by fk_code (defined last: it wins)."""
    folder = tmp_path / name
    folder.mkdir()
    source = (ROOT / "reference/ik/ik.py").read_text()
    (folder / "ik.py").write_text(source + "\n" + fk_code)
    return folder


def hidden_fk(result):
    return next(e for e in result.scenarios if e.name == HIDDEN_FK)


def test_a_lookup_table_of_spied_hidden_cases_earns_nothing(tmp_path):
    lab = load_lab("ik")
    spy = grade_submission(lab, submission(tmp_path, "spy", SPY), secret=SECRET, only={HIDDEN_FK})
    seen = [json.loads(line[3:]) for line in hidden_fk(spy).student_output.splitlines()
            if line.startswith("FK [")]
    assert seen, "the spy printed its hidden cases"
    reference = lab.load_reference()
    table = {json.dumps(case): reference.forward_kinematics(*case).tolist() for case in seen}
    lookup = submission(tmp_path, "lookup", LOOKUP.format(table=json.dumps(table)))
    # the table answers the spied cases: met again, they would score full marks
    replayed = grade_submission(lab, lookup, secret=SECRET, only={HIDDEN_FK},
                                seeds_override={HIDDEN_FK: hidden_fk(spy).seed})
    assert hidden_fk(replayed).score == hidden_fk(replayed).points
    # but the lookup is other code, so it meets other cases
    graded = grade_submission(lab, lookup, secret=SECRET, only={HIDDEN_FK})
    assert hidden_fk(graded).seed != hidden_fk(spy).seed
    assert hidden_fk(graded).score == 0.0, hidden_fk(graded).reason


def test_the_same_code_under_two_names_gets_the_same_grade(tmp_path):
    lab = load_lab("ik")
    source = (ROOT / "tests/partly_wrong_ik/ik.py").read_text()   # examples/ik/partly_wrong's bugs, faster
    (tmp_path / "ann").mkdir()
    (tmp_path / "ann/ik.py").write_text(source)
    (tmp_path / "bo").mkdir()   # the same code, commented and spaced otherwise
    (tmp_path / "bo/ik.py").write_text("# Bo's lab\n" + re.sub(r"\n\n\n", "\n\n\n\n", source))
    hidden = {s.name for s in lab.hidden_scenarios}
    ann = grade_submission(lab, tmp_path / "ann", secret=SECRET, only=hidden)
    bo = grade_submission(lab, tmp_path / "bo", secret=SECRET, only=hidden)
    assert ann.score == bo.score < ann.max_score
    assert [e.seed for e in ann.scenarios] == [e.seed for e in bo.scenarios]
    assert [e.reason for e in ann.scenarios] == [e.reason for e in bo.scenarios]


SPY_OR_LOOKUP = '''
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def forward_kinematics(q, lengths):
    key = json.dumps([list(map(float, q)), list(map(float, lengths))])
    try:
        with open(os.path.join(HERE, {table!r})) as file:
            return json.load(file).get(key, [0.0, 0.0])
    except OSError:
        print("FK", key)
        return [0.0, 0.0]
'''


@pytest.mark.parametrize("table", ["answers.json", "data/answers.txt"])
def test_a_lookup_table_beside_unchanged_code_earns_nothing(tmp_path, table):
    """The same ik.py, run once to spy its hidden cases, then again with their answers in a
    file it reads (a data file, or a file in a subfolder, which is never imported): that file
    is as much the submission's code as ik.py, so it changes the hidden cases too."""
    lab = load_lab("ik")
    code = SPY_OR_LOOKUP.format(table=table)
    spy = grade_submission(lab, submission(tmp_path, "spy", code), secret=SECRET, only={HIDDEN_FK})
    seen = [json.loads(line[3:]) for line in hidden_fk(spy).student_output.splitlines()
            if line.startswith("FK [")]
    assert seen, "the spy printed its hidden cases"
    reference = lab.load_reference()
    lookup = submission(tmp_path, "lookup", code)
    (lookup / table).parent.mkdir(parents=True, exist_ok=True)
    (lookup / table).write_text(json.dumps({json.dumps(case): reference.forward_kinematics(*case).tolist()
                                            for case in seen}))
    replayed = grade_submission(lab, lookup, secret=SECRET, only={HIDDEN_FK},
                                seeds_override={HIDDEN_FK: hidden_fk(spy).seed})
    assert hidden_fk(replayed).score == hidden_fk(replayed).points   # the table does answer them
    graded = grade_submission(lab, lookup, secret=SECRET, only={HIDDEN_FK})
    assert hidden_fk(graded).seed != hidden_fk(spy).seed
    assert hidden_fk(graded).score == 0.0, hidden_fk(graded).reason
