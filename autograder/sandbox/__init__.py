"""The grader's side of isolation. Student code never runs in the grader's process.

    student_process  the grader's end of the pipe: call a function in a worker, get plain data
    isolation        the sandbox: the mode chosen (jail, basic or process), uid slots, each worker's
                     cell (command line, mounts, limits), shielded folders, temp folders
    forkserver       one jailed forkserver per submission, a fresh worker forked per scenario
    processes        process mode, where there is no fork (Windows): a fresh interpreter per
                     worker, the same protocol over its standard pipes, no jail
    errors           what student code can cause: raised, crashed, timed out, bad value
    cores            one core for a grading process and its worker

The worker's side, what runs inside the sandbox and seals it from within (seal.py), is
autograder/worker/.
"""
