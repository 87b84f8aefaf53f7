"""What people read.

    page      report.html: one submission's scores, reasons and pictures
    outputs   the files written per submission (bounded, atomic) and grades.csv
    summary   summary.html: the class at a glance
"""
