"""A class at once.

    grading     find the submissions, grade them in parallel, resumably; the class files
    work        the unit of work both the local pool and the cluster run
    cluster     the same work on a Dask cluster
    similarity  submissions that share code beyond the template
"""
