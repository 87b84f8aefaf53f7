"""Where a lab is delivered and graded besides the command line, one module a platform:

    nbgrader   an nbgrader course (JupyterHub): the lab as a notebook with autograded check cells
    notebook   the kernel's side of those cells: grade the notebook's own functions, show the plots
    nbgrader_grades  a course read back: its submissions and nbgrader's scores, beside robograde's
    gradescope autograder.zip, and the run inside Gradescope's container
    bundle     the student's release zip: template, handout, public scenarios, the engine
    scaffold   `robograde new LAB`: a lab that grades out of the box

Every platform grades through the same pipeline (autograder/pipeline.py): the same scenarios,
the same sandboxed worker, the same seeds, so a submission scores the same everywhere.
"""
