"""What instructors hand out.

    templates        the student template, generated from the reference (solution markers)
    bundle           the students' zip: template, handout, public scenarios, the engine
    behaviour_audit  refuses a bundle whose code reproduces a graded function (audit_child runs it)
    archive          deterministic zip files
    scaffold         `robograde new LAB`: a lab that grades out of the box
"""
