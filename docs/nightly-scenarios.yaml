# The default nightly stability matrix (docs/nightly.md). Paths are relative to this file: the
# cycles are the ones `make pipeline` writes under runs/pipeline/ at the repository's root.
#
#   ./build/gaitcoach regress --scenarios docs/nightly-scenarios.yaml --db runs/nightly.db \
#       --out runs/nightly/latest --junit runs/nightly/junit.xml
#
# Every cell: 30 seeded trials on the papers' 11.3 m course, the documented uncertainty model.
# The seeds stay the same from night to night, so an unchanged build reproduces its results
# exactly and any difference comes from the code or the cycles.
description: gaitcoach nightly stability regression, both engines' cycles open-loop, the advised cycle and the learned policies, the ZMP cycle and Algorithm 1 on MuJoCo too
cells:
  - name: zmp-open-loop
    cycle: ../runs/pipeline/cycles/zmp
    policy: open-loop
    policy_dir: null
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: sine-open-loop
    cycle: ../runs/pipeline/cycles/sine
    policy: open-loop
    policy_dir: null
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: zmp-advised
    cycle: ../runs/pipeline/cycles/zmp-advised
    policy: advised
    policy_dir: null
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: zmp-closed-loop
    cycle: ../runs/pipeline/cycles/zmp-advised
    policy: closed-loop
    policy_dir: ../runs/pipeline/policies/zmp
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: zmp-closed-loop-limited
    cycle: ../runs/pipeline/cycles/zmp-advised
    policy: closed-loop-limited
    policy_dir: ../runs/pipeline/policies/zmp
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: zmp-sensor-joint
    cycle: ../runs/pipeline/cycles/zmp-advised
    policy: sensor-joint
    policy_dir: ../runs/pipeline/policies/zmp
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: zmp-sensor-joint-interval-5
    cycle: ../runs/pipeline/cycles/zmp-advised
    policy: sensor-joint
    policy_dir: ../runs/pipeline/policies/zmp
    correction_interval: 5
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  - name: sine-sensor-joint-interval-5
    cycle: ../runs/pipeline/cycles/sine
    policy: sensor-joint
    policy_dir: ../runs/pipeline/policies/zmp
    correction_interval: 5
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
  # The second opinion (docs/second-opinion.md): the ZMP cycle and Algorithm 1 on MuJoCo, the same
  # seeds, so that a change that moves one engine's result and not the other's shows.
  - name: zmp-open-loop-mujoco
    cycle: ../runs/pipeline/cycles/zmp
    policy: open-loop
    policy_dir: null
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
    physics: mujoco
  - name: zmp-closed-loop-mujoco
    cycle: ../runs/pipeline/cycles/zmp-advised
    policy: closed-loop
    policy_dir: ../runs/pipeline/policies/zmp
    uncertainty: default
    trials: 30
    course_m: 11.3
    seed: 1001
    physics: mujoco
