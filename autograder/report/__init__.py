"""What people read.

    page      report.html: one submission's scores, reasons and pictures
    outputs   the files written per submission (bounded, atomic) and grades.csv
    summary   summary.html: the class at a glance

The modules compute what the pages show; templates/ lays it out (Jinja2, autoescaped, so
every student-controlled text is escaped). To change the report's look, edit
templates/report.html and templates/style.css; the summary's is templates/summary.html with
style.css and summary.css; a Gradescope test's HTML is templates/gradescope_test.html.
"""
