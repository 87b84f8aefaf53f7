"""Similar-submission flags for the TA: shown in OUT/summary.html only, never to a student.

Token fingerprints with winnowing (Schleimer, Wilkerson, Aiken 2003, the idea behind MOSS):

1. Each graded file of a submission (a .py file at its top: exactly what the worker imports),
   in name order and SOURCE_CHARS at most in all, becomes a stream of Python tokens with
   identifiers, strings and comments normalised away (renaming variables or rewording
   comments changes nothing; keywords, operators, numbers and indentation are kept).
2. Every run of K consecutive tokens is hashed; in each window of W consecutive hashes the
   smallest is kept. Two submissions sharing a run of at least K + W - 1 tokens are
   guaranteed to share a fingerprint.
3. Fingerprints of the lab's student template (the code everybody was given) are dropped, and
   so are those found in more than `common_limit(n)` submissions: code most of the class
   writes alike (a textbook formula) is no evidence of copying.
4. similarity(A, B) = |A & B| / |A | B| (Jaccard) over the remaining fingerprints; pairs at or
   above THRESHOLD are flagged, submissions with fewer than MIN_FINGERPRINTS are not compared.

Example: two copies of one file with every variable renamed score 1.0; two honest solutions
of the same lab typically score below 0.3. A flag is a reason to read both files, not a verdict.
Pairs are counted through an inverted index (fingerprint -> submissions), so a MOOC-sized
batch costs about the number of shared fingerprints, not n squared.

A batch takes each submission's fingerprints from its staged copy while grading it
(work.grade_one keeps them in grading.json), so nothing is staged again for this check, and
SOURCE_CHARS bounds its cost per submission whatever the submission holds.
"""
import hashlib
import io
import keyword
import tokenize
from collections import Counter, defaultdict

from autograder.grade.staging import SubmissionError, stage
from autograder.worker.sources import module_files

K = 12                 # tokens per hashed run
WINDOW = 6             # hashes per winnowing window
THRESHOLD = 0.7        # Jaccard similarity that flags a pair
MIN_FINGERPRINTS = 15  # smaller submissions (a stub, an empty file) are never flagged
MAX_PAIRS = 50         # shown in summary.html, most similar first
SOURCE_CHARS = 50_000  # of graded source per submission: ten long solutions of a lab

_DROPPED = {tokenize.COMMENT, tokenize.NL, tokenize.ENCODING, tokenize.ENDMARKER}
_SYMBOL = {tokenize.STRING: "S", tokenize.NEWLINE: ";", tokenize.INDENT: "{", tokenize.DEDENT: "}"}


def normalised_tokens(text):
    """The token stream with names -> "V" and strings -> "S"; a file that does not tokenize
    (a syntax error) contributes the tokens before the error."""
    found = []
    try:
        for token in tokenize.generate_tokens(io.StringIO(text).readline):
            if token.type in _DROPPED:
                continue
            if token.type == tokenize.NAME:
                found.append(token.string if keyword.iskeyword(token.string) else "V")
            else:
                found.append(_SYMBOL.get(token.type, token.string))
    except (tokenize.TokenError, SyntaxError):
        pass
    return found


def _hash(tokens):
    return int.from_bytes(hashlib.blake2b("\x1f".join(tokens).encode(), digest_size=8).digest(), "big")


def winnow(tokens, k=K, window=WINDOW):
    """The fingerprints of one token stream: the smallest hash of each window of k-gram hashes."""
    hashes = [_hash(tokens[i:i + k]) for i in range(len(tokens) - k + 1)]
    if len(hashes) <= window:
        return set(hashes)
    return {min(hashes[i:i + window]) for i in range(len(hashes) - window + 1)}


def text_fingerprints(texts):
    prints = set()
    for text in texts:
        prints |= winnow(normalised_tokens(text))
    return prints


def python_texts(folder, limit=SOURCE_CHARS):
    """The texts of the files a worker grades in `folder` (worker/sources.py), nothing else,
    `limit` characters in all."""
    texts = []
    for path in module_files(folder).values():
        if limit <= 0:
            break
        with open(path, encoding="utf-8", errors="replace") as handle:
            texts.append(handle.read(limit))
        limit -= len(texts[-1])
    return texts


def folder_fingerprints(folder):
    """Fingerprints of the graded files of a staged submission (or of any folder)."""
    return text_fingerprints(python_texts(folder))


def submission_fingerprints(source, module=None):
    """Fingerprints of a submission folder or zip, staged with the grader's own rules (a
    notebook's then from the module rebuilt from it, given the lab's module name)."""
    try:
        staged = stage(source, module=module)
    except SubmissionError:
        return set()
    try:
        return folder_fingerprints(staged.folder)
    finally:
        staged.cleanup()


def common_limit(n):
    """A fingerprint in more submissions than this is common code, not a copy: with 200
    submissions, 20; never below 4 (small tests) nor above 50 (bounds the pairs of a MOOC)."""
    return max(4, min(50, n // 10))


def similar_pairs(fingerprints, lab, threshold=THRESHOLD):
    """[{"a", "b", "similarity", "shared"}] for the pairs of {name: fingerprints} (each
    submission's folder_fingerprints) at or above threshold, most similar first (at most
    MAX_PAIRS)."""
    template = folder_fingerprints(lab.template_dir) if lab.template_dir.is_dir() else set()
    prints = {name: set(found) - template for name, found in fingerprints.items()}
    owners = defaultdict(list)
    for name, found in prints.items():
        for fingerprint in found:
            owners[fingerprint].append(name)
    limit = common_limit(len(prints))
    common = {f for f, names in owners.items() if len(names) > limit}
    size = {name: len(found - common) for name, found in prints.items()}
    shared = Counter()
    for fingerprint, names in owners.items():
        if fingerprint in common or len(names) < 2:
            continue
        names = sorted(names)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                shared[a, b] += 1
    pairs = []
    for (a, b), count in shared.items():
        if min(size[a], size[b]) < MIN_FINGERPRINTS:
            continue
        score = count / (size[a] + size[b] - count)
        if score >= threshold:
            pairs.append({"a": a, "b": b, "similarity": round(score, 3), "shared": count})
    pairs.sort(key=lambda p: (-p["similarity"], p["a"], p["b"]))
    return pairs[:MAX_PAIRS]
