description: two cells
cells:
  - name: zmp-open-loop
    cycle: cycle      # a cycle directory
    policy: open-loop
    policy_dir: null
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1
  - name: gated
    cycle: cycle
    policy: closed-loop
    policy_dir: policy
    gate_k: 2.5
    correction_rate_mm_per_s: 20
  - name: every-fifth
    cycle: cycle
    policy: sensor-joint
    policy_dir: policy
    uncertainty: none
    correction_interval: 5
