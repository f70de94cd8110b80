format: jb-book
root: intro
chapters:
  - file: method
  - file: experiment1
  - file: experiment2
  - file: experiment3
  - file: learning_rules
  - file: summary
  - file: in_motion
  - file: leg
  - file: own_recording
  - file: thesis_to_code
  - file: api
