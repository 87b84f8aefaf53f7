"""What a lab is made of, and how the engine finds one.

    scenario   the lab author's API: @scenario, Verdict, Tally, expect_* comparisons
    plots      figures for the report: colours, new_figure, figure_png
    recorded   expected.json: answers recorded at release from the grader-only oracle
    discovery  a lab is a folder under assignments/: load_lab, all_lab_names
"""
