format: jb-book
root: intro
chapters:
  - file: method
  - file: experiment1
  - file: experiment2
  - file: experiment3
  - file: summary
  - file: own_recording
  - file: api
