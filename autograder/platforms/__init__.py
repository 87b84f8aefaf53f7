"""Where a lab is delivered and graded besides the command line, one module a platform:

    nbgrader         an nbgrader course (JupyterHub): the lab as a notebook with check cells
    notebook         the kernel's side of those cells: grade the notebook's own functions
    nbgrader_grades  a course read back: its submissions and nbgrader's scores
    gradescope       autograder.zip, and the run inside Gradescope's container
    gradescope_results  results.json: a test per scenario, within Gradescope's sizes
    canvas           the gradebook export for Canvas

Every platform grades through the same pipeline (autograder/grade/pipeline.py): the same
scenarios, the same sandboxed worker, the same seeds, so a submission scores the same everywhere.
"""
