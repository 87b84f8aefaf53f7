"""One submission, step by step: load, isolate, run, measure, score.

    staging    load: copy the submission's gradable files into a private folder
    seeds      the course secret and the seeds of hidden cases
    pipeline   run every scenario in the sandbox, measure and score it
"""
