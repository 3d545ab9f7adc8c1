# Stand-in "real" participants for the calibration demo (issue 18): simulated
# people whose settings differ from the model's defaults. `sari calibrate` fits
# twins to their recordings; `sari run DIR/twins.yaml` runs the twins through
# this same protocol; `sari report RUN --twins TWIN_RUN` puts both side by side.
study: calibration_demo
version: "1"
seed: 18

participants:
  simulated:
    count: 4
    style_pool: [direct, arc, cautious]
    sigma: 0.15
    delay: 0.3
    speed: 0.8
    probe_after: 1.0
    patience: 0.3
    agree_cos: 0.9

phases:
  - name: base                 # No Assist: the motor parameters
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 3

  - name: assisted             # Bayes vs. No Assist: the intervention rule, and the effort compared
    requires: [base]
    tasks: [notepad, tape]
    conditions: [bayes, noassist]
    known_goals: [notepad, tape]
    trials_per_task: 2
